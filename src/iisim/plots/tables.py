"""Reading a simulated observation table for plotting: columns as arrays, baselines in
table order, per-night masks and tracks, and gaps between nights.

Shared by every figure module; no drawing here.
"""

from __future__ import annotations

import numpy as np

def column_values(table, name) -> np.ndarray:
    """Column ``name`` as a plain float array (Column, MaskedColumn or Quantity)."""
    col = table[name]
    return np.asarray(getattr(col, "value", col), dtype=float)


def baseline_index(table):
    """(names in table order, index of each row's baseline in that order)."""
    if "ap_i" in table.colnames and "ap_j" in table.colnames:
        ai = np.asarray(table["ap_i"], dtype=np.int64)
        aj = np.asarray(table["ap_j"], dtype=np.int64)
        key = ai * (int(aj.max()) + 1) + aj
    else:
        key = np.asarray(table["baseline"])
    _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    names = np.asarray(table["baseline"])[first[order]]
    return [str(n) for n in names], rank[inverse.ravel()]


def night_mask(table, night):
    nights = np.asarray(table["night"])
    mask = nights == night
    if not mask.any():
        have = ", ".join(str(n) for n in np.unique(nights))
        raise ValueError(f"night must be one of the table's nights (0-based: {have}), "
                         f"got {night!r}")
    return mask


def tracks(table, mask):
    """Per-baseline, time-ordered rows of ``mask``: list of (index, name, row indices)."""
    names, bidx = baseline_index(table)
    rows = np.flatnonzero(mask)
    mjd = column_values(table, "mjd")[rows]
    order = np.lexsort((mjd, bidx[rows]))
    rows, b = rows[order], bidx[rows][order]
    cuts = np.flatnonzero(np.diff(b)) + 1
    return names, [(int(b[g[0]]), names[b[g[0]]], g_rows)
                   for g, g_rows in zip(np.split(np.arange(len(rows)), cuts),
                                        np.split(rows, cuts))]


def break_gaps(mjd, *ys):
    """Insert NaN where consecutive times are far apart, so lines break between nights."""
    if len(mjd) < 3:
        return (mjd,) + ys
    step = np.diff(mjd)
    gap = np.flatnonzero(step > 3.0 * np.median(step)) + 1
    out = [np.insert(np.asarray(a, dtype=float), gap, np.nan) for a in (mjd,) + ys]
    return tuple(out)


def title_name(table):
    return str(table.meta.get("scenario", "simulation"))


def default_baselines(table, n=2):
    """The baselines shown by :func:`vis2_vs_time` when none are given.

    The first ``n`` baselines (table order) whose median projected lengths differ by more
    than 2 % from each other, so that the panels show different |V|^2 (on the square
    panel layout the paper's disjoint pairs (T1, T2), (T3, T4) are redundant); filled up
    in table order when there are fewer distinct lengths.
    """
    names, bidx = baseline_index(table)
    lengths = baseline_medians(table, bidx, len(names))
    chosen = []
    for k, length in enumerate(lengths):
        if all(abs(length - lengths[j]) > 0.02 * max(length, lengths[j]) for j in chosen):
            chosen.append(k)
    chosen += [k for k in range(len(names)) if k not in chosen]
    return [names[k] for k in chosen[:n]]


def check_baselines(wanted, names) -> list:
    """``wanted`` as a list, or a ValueError naming the baselines not among ``names``."""
    wanted = list(wanted)
    missing = [b for b in wanted if b not in names]
    if missing:
        raise ValueError(f"baselines {missing} are not in the table (it has "
                         f"{', '.join(names[:20])}{' ...' if len(names) > 20 else ''})")
    return wanted


def baseline_medians(table, bidx=None, n=None, column="uv_dist", mask=None) -> np.ndarray:
    """Median of ``column`` per baseline (table order) over the rows of ``mask`` (default
    all), (n_baselines,), NaN for a baseline without rows: one sort of the table, not one
    pass per baseline (4,950 baselines x 3 M rows: 1 s, not 10)."""
    if bidx is None:
        names, bidx = baseline_index(table)
        n = len(names)
    values = column_values(table, column)
    if mask is not None:
        values, bidx = values[mask], bidx[mask]
    order = np.lexsort((values, bidx))
    counts = np.bincount(bidx, minlength=n)
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    top = max(len(values) - 1, 0)
    lo = values[order[np.minimum(start + (counts - 1) // 2, top)]]
    hi = values[order[np.minimum(start + counts // 2, top)]]
    return np.where(counts > 0, 0.5 * (lo + hi), np.nan)


def spread_baselines(table, n=5, mask=None):
    """``n`` baselines spread over the range of projected lengths (of the rows of
    ``mask``, default all): those at n evenly spaced ranks of the median length, shortest
    to longest, distinct. For drawing a few tracks of an array of hundreds of baselines."""
    names, bidx = baseline_index(table)
    lengths = baseline_medians(table, bidx, len(names), mask=mask)
    by_length = np.argsort(lengths, kind="stable")[: int(np.sum(np.isfinite(lengths)))]
    picks = by_length[np.unique(np.round(np.linspace(0, len(by_length) - 1,
                                                     min(n, len(by_length)))).astype(int))]
    return [names[k] for k in picks]


def night_date(table, mask):
    return str(np.asarray(table["time_utc"])[np.flatnonzero(mask)[0]])[:10]

