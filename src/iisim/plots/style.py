"""Shared look of the iisim figures: sizes, resolution and one colour per baseline.

Every figure colours a baseline by its position in the table's baseline order (which is
the order of :func:`iisim.geometry.pair_indices`), so "P1-P2" has the same colour in the
layout, the (u, v) coverage, the |V|^2 map and the signal plots.
"""

from __future__ import annotations

import numpy as np
from astropy import constants, units
from matplotlib import colormaps

DPI = 150                  # every figure, on screen and in files
V2_LABEL = r"$|V|^2$"
R_SUN_LS = float((constants.R_sun / constants.c).to_value(units.s))   # IAU nominal, 2.3206 ls
SINGLE = (6.4, 4.8)        # one panel (inches)
DOUBLE = (12.8, 5.2)       # two panels side by side

DISH_COLOUR = "saddlebrown"    # the paper's brown dish outline
PANEL_COLOUR = "black"
END_COLOUR = "darkred"         # the paper's dark red dot at the end of each track
MAP_CMAP = "Greys"             # |V|^2 map: grey so the coloured tracks stand out
DENSITY_CMAP = "Greys"         # (u, v) density of a large array, likewise
MAX_LABELLED = 15              # baselines drawn one by one and named in legends
# Above this many baselines (16 telescopes) the (u, v) coverage is a density image with
# a few named tracks, and the layout draws no baseline lines: thousands of tracks or
# lines only fill the panel (and a PDF) with grey.
MAX_TRACKS = 120
N_SPREAD = 5                   # named tracks on a density image, shortest to longest

# tab10, then the light shades of tab20: the first ten baselines keep the same colours
# whatever the array size.
_PALETTE = tuple(colormaps["tab10"].colors) + tuple(colormaps["tab20"].colors[1::2])


def baseline_colour(index: int, n_baselines: int | None = None):
    """Colour of baseline number ``index`` (0-based, table order).

    tab10 for the first ten, the light tab20 shades for the next ten, cycling beyond.
    ``n_baselines`` is accepted for call-site clarity; the colour depends on ``index`` only.
    """
    return _PALETTE[index % len(_PALETTE)]


def baseline_colours(names) -> dict:
    """``{baseline name: colour}`` for baseline names in table order."""
    names = list(names)
    return {name: baseline_colour(k, len(names)) for k, name in enumerate(names)}


def unique_in_order(values) -> np.ndarray:
    """Distinct values of ``values`` in order of first appearance."""
    values = np.asarray(values)
    _, first = np.unique(values, return_index=True)
    return values[np.sort(first)]


def error_decimals(error: float, digits: int = 2) -> int:
    """Decimal places that show ``error`` to ``digits`` significant figures (negative:
    rounding to tens, hundreds, ...). A value is written to the same place as its error
    (Particle Data Group convention, simplified to a fixed number of digits)."""
    error = abs(float(error))
    if not np.isfinite(error) or error == 0.0:
        return 3
    return digits - 1 - int(np.floor(np.log10(error)))


def format_estimate(value: float, minus: float, plus: float, digits: int = 2) -> str:
    """``value`` with asymmetric errors as TeX, each rounded to the place of the smaller
    error's ``digits`` significant figures: 87.578, 0.275, 0.292 -> '87.58^{+0.29}_{-0.28}'.
    Symmetric errors (equal once rounded) give '87.58 \\pm 0.28'."""
    places = error_decimals(min(abs(minus), abs(plus)), digits)

    def fmt(x):
        return f"{round(x, places):.{max(places, 0)}f}"

    lo, hi = fmt(abs(minus)), fmt(abs(plus))
    if lo == hi:
        return f"{fmt(value)} \\pm {lo}"
    return f"{fmt(value)}^{{+{hi}}}_{{-{lo}}}"


def tex_sci(value: float, digits: int = 3) -> str:
    """``value`` in TeX scientific notation to ``digits`` significant figures:
    1.0323e7 -> '1.03 \\times 10^{7}' (numbers from 0.01 to 1000 stay plain)."""
    value = float(value)
    if value == 0.0 or not np.isfinite(value) or 1e-2 <= abs(value) < 1e3:
        return f"{value:.{digits}g}"
    exponent = int(np.floor(np.log10(abs(value))))
    mantissa = value / 10.0 ** exponent
    if round(abs(mantissa), digits - 1) >= 10.0:   # 9.999e6 rounds up to 10.0
        mantissa, exponent = mantissa / 10.0, exponent + 1
    return f"{mantissa:.{digits - 1}f} \\times 10^{{{exponent}}}"
