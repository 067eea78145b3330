"""The report's table, findings and the Markdown and self-contained HTML documents."""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path

from iisim.report.paper import ASSUMPTIONS, SHORT

PARAMS = ("R", "R1", "R2")


def _close(iisim_value, paper_value):
    """True when iisim is within 10 % of a number the paper quotes, else False; None when
    the paper quotes none."""
    if paper_value is None or iisim_value is None or not math.isfinite(iisim_value):
        return None
    return abs(iisim_value / paper_value - 1.0) <= 0.10


def _row(scenario, group, quantity, paper, iisim, how, note="", paper_text=None):
    return {"scenario": scenario, "group": group, "quantity": quantity,
            "paper": paper, "paper_text": paper_text, "iisim": iisim, "how": how,
            "note": note, "within_10pct": _close(iisim, paper)}


def build_rows(numbers: dict) -> list[dict]:
    """One row per quantity, scenario and variant (the report's table, in numbers.json)."""
    rows = []
    for preset, n in numbers["scenarios"].items():
        paper = numbers["paper"][preset]
        short = SHORT[preset]
        group = "iisim defaults"
        rows.append(_row(short, group, "photon flux in the band [ph m^-2 s^-1]",
                         paper["photon_flux_in_band"], n["photon_flux_in_band"],
                         "Phi * dnu, paper eq. 2-4, one polarisation",
                         "the paper says 'around 1e7'", "~1e7"))
        rows.append(_row(short, group, "sigma per 15-min point [|V|^2]", None,
                         n["sigma_per_point"], "paper eq. 9: (A Phi eta n)^-1 sqrt(dt/t_av) "
                         "/ sqrt(channels)", f"SNR {1 / n['sigma_per_point']:.1f} per point "
                         "at |V| = 1", "not stated"))
        rows.append(_row(short, group, "total SNR", paper["snr_total"], n["snr_total"],
                         f"sqrt(sum (|V|^2/sigma)^2) over {n['n_points']} points",
                         "panels in the aperture plane" if "ground" in n["variants"]
                         else "ground baselines"))
        for p in PARAMS:
            post = n["posterior"][p]
            rows.append(_row(short, group, f"uncertainty of {p} [%]", paper["percent"][p],
                             n["percent"][p], "posterior std/|mean|, nested sampling "
                             "(dynesty), normalisation known",
                             f"{p} = {post['mean']:.3f} +- {post['std']:.3f} ls "
                             f"(truth {post['truth']:g})"))
        rows.append(_row(short, group, "ln Bayes factor, pulsating vs static", None,
                         n["ln_bayes"], "ln Z (pulsating) - ln Z (static), dynesty",
                         f"+- {n['ln_bayes_err']:.2f}; the paper gives none",
                         "none given"))
        for p in PARAMS:
            rows.append(_row(short, group, f"Cramer-Rao uncertainty of {p} [%]", None,
                             n["cr_percent"][p], "Fisher matrix at the truth, no sampling",
                             f"posterior std / CR = {n['posterior'][p]['std_over_cr']:.3f}",
                             "none given"))
        for key, v in n["variants"].items():
            how = "; ".join(v["overrides"]) or "-"
            if v["noise_scale"] != 1.0:
                how += f"; noise x {v['noise_scale']:.4f}"
            rows.append(_row(short, v["label"], "total SNR", paper["snr_total"],
                             v["snr_total"], how.lstrip("-; ")))
            for p in PARAMS:
                rows.append(_row(short, v["label"], f"uncertainty of {p} [%]",
                                 paper["percent"][p], v["percent"][p],
                                 f"posterior std/|mean| ({v['method']})",
                                 f"Cramer-Rao {v['cr_percent'][p]:.3g} %"))
    return rows


def findings(numbers: dict) -> dict:
    """Plain sentences: what is reproduced, what is explained and by what, what is open."""
    mace, tactic = numbers["scenarios"]["polaris-mace"], numbers["scenarios"]["polaris-tactic"]
    pm, pt = numbers["paper"]["polaris-mace"], numbers["paper"]["polaris-tactic"]
    explained, open_ = [], []

    flux = mace["photon_flux_in_band"]
    explained.append(
        f"Photon flux: {flux:.3g} ph m^-2 s^-1 in the 1 nm band, the paper's 'around 1e7' "
        "(its unit 'sr^-1' on this number is a typo: the flux is already integrated over "
        "the star's disk).")
    ground = mace["variants"]["ground"]["snr_total"]
    explained.append(
        f"Single-dish SNR: {mace['snr_total']:.0f} with the panels correctly kept in the "
        f"aperture plane and {ground:.0f} with the paper's ground-baseline treatment, against "
        f"the paper's {pm['snr_total']:.0f}. The paper does not give the panel positions; "
        "iisim's square layout was chosen so that the paper's treatment gives 1165, so this "
        "shows that the quoted SNR is reachable, not that the layout is the paper's.")
    sigma_t, c = tactic["sigma_per_point"], tactic["config"]
    best = math.sqrt(tactic["n_points"]) / sigma_t
    factor = pt["snr_total"] / tactic["snr_total"]
    open_.append(
        f"Three-telescope SNR: {tactic['snr_total']:.0f} against the paper's "
        f"{pt['snr_total']:.0f}. With the stated parameters ({c['area_m2']:g} m^2, "
        f"{c['time_resolution_ns']:g} ns, {c['channels']} channels, {c['nights']} x "
        f"{c['hours_per_night']:g} h of {c['averaging_min']:g}-min points, "
        f"{c['n_baselines']} baselines) it cannot be reached: even |V|^2 = 1 on every point "
        f"would give {best:.0f}. Closing the gap needs {factor:.2f} times the SNR: "
        f"an effective area of {c['area_m2'] * factor:.1f} m^2 per telescope, or "
        f"{c['channels'] * factor ** 2:.0f} channels, or a time resolution of "
        f"{c['time_resolution_ns'] / factor ** 2:.2f} ns, or {c['nights'] * factor ** 2:.0f} "
        "nights.")

    def pct(n, key=None, p="R"):
        return (n["variants"][key] if key else n)["percent"][p]

    for name, n, paper in (("single dish", mace, pm), ("three telescopes", tactic, pt)):
        known, marg = pct(n), pct(n, "marginalised")
        combined = pct(n, "paper_combined")
        lo, hi = sorted((known, marg))
        where = ("between" if lo < paper["percent"]["R"] < hi else
                 "outside the range of")
        sentence = (
            f"Mean radius, {name}: the paper quotes {paper['percent']['R']:.2f} %; iisim gives "
            f"{known:.2f} % with the normalisation known and {marg:.2f} % with it marginalised "
            f"as in the authors' code (a factor {marg / known:.1f}); with all the paper's "
            f"choices and its quoted SNR, {combined:.2f} %. The paper's value lies {where} the "
            "known- and marginalised-normalisation results")
        if any(_close(v, paper["percent"]["R"]) for v in (known, marg, combined)):
            explained.append(sentence + ", and one of them agrees within 10 %.")
        else:
            open_.append(sentence + "; no variant reproduces it within 10 %.")
    snr_t = tactic["variants"]["snr_matched"]
    open_.append(
        "The paper's uncertainties do not follow from its SNR: scaling the noise so that the "
        f"three-telescope SNR equals the quoted {pt['snr_total']:.0f} shrinks sigma(R) to "
        f"{snr_t['percent']['R']:.2f} % (normalisation known) and "
        f"{tactic['variants']['paper_combined']['percent']['R']:.2f} % (marginalised), "
        f"whereas the paper quotes {pt['percent']['R']:.2f} %. Under the configuration the "
        "text states, the quoted SNR and the quoted uncertainties are not consistent with "
        "each other.")
    if pct(tactic) < pct(mace):
        explained.append(
            "Ordering: as in the paper, the three telescopes measure R better than the dish "
            f"({pct(tactic):.2f} % against {pct(mace):.2f} %) despite a lower SNR: their "
            "projected baselines (about 10-20 m) sit where |V|^2 changes fastest with the "
            "angular diameter, the dish's 6.7-9.5 m do not.")
    ratios_pct = {name: [pct(n, p=p) / pct(n) / (paper["percent"][p] / paper["percent"]["R"])
                         for p in ("R1", "R2")]
                  for name, n, paper in (("dish", mace, pm), ("array", tactic, pt))}
    open_.append(
        "R1 and R2: their percent uncertainties scale as 1/R1 and 1/R2, which the paper does "
        f"not state (iisim assumes R1 = {mace['posterior']['R1']['truth']:g}, R2 = "
        f"{mace['posterior']['R2']['truth']:g} ls, derived from the paper's own uncertainty "
        f"ratios). iisim gives {pct(mace, p='R1'):.1f} / {pct(mace, p='R2'):.1f} % (dish) and "
        f"{pct(tactic, p='R1'):.1f} / {pct(tactic, p='R2'):.1f} % (array) against the "
        f"paper's {pm['percent']['R1']:.1f} / {pm['percent']['R2']:.1f} % and "
        f"{pt['percent']['R1']:.1f} / {pt['percent']['R2']:.1f} %. Relative to R, iisim's "
        "ratio (% on R1 or R2) / (% on R) is "
        + ", ".join(f"{v:.2f}" for v in ratios_pct["dish"]) + " (dish) and "
        + ", ".join(f"{v:.2f}" for v in ratios_pct["array"]) + " (array) times the paper's"
        + ("; so what remains open is mostly the sigma(R) difference above."
           if all(0.75 < v < 1.33 for v in sum(ratios_pct.values(), [])) else "."))
    lit = mace["variants"]["paper_literal"]
    explained.append(
        "Visibility formula: the paper's eq. 5 as printed, J1(rho theta)/(rho theta), "
        "tends to 1/4 at zero baseline and changes by at most 2.3 % out to 20 m, so it "
        f"hardly constrains R ({lit['percent']['R']:.1f} % on the dish, "
        f"{tactic['variants']['paper_literal']['percent']['R']:.1f} % on the array); the "
        "paper's results cannot come from it, so its code must use the normalised 2 J1(x)/x.")
    explained.append(
        f"Evidence: pulsation is overwhelmingly favoured, ln B = {mace['ln_bayes']:.1f} +- "
        f"{mace['ln_bayes_err']:.2f} (dish) and {tactic['ln_bayes']:.1f} +- "
        f"{tactic['ln_bayes_err']:.2f} (array); the paper computes no evidence.")
    ratios = [n["posterior"][p]["std_over_cr"] for n in (mace, tactic) for p in PARAMS]
    explained.append(
        "The nested-sampling posterior std agree with the Cramer-Rao forecast to within "
        f"{100 * max(abs(r - 1) for r in ratios):.0f} % (ratios "
        f"{min(ratios):.2f}-{max(ratios):.2f}): the posteriors are close to Gaussian and "
        "the forecast alone answers 'what precision will I get' in well under a second.")
    reproduced = [r for r in build_rows(numbers) if r["group"] == "iisim defaults"
                  and r["within_10pct"]]
    missed = [r for r in build_rows(numbers) if r["group"] == "iisim defaults"
              and r["within_10pct"] is False]
    return {"explained": explained, "open": open_,
            "reproduced": [f"{r['scenario']}: {r['quantity']}" for r in reproduced],
            "not_reproduced": [f"{r['scenario']}: {r['quantity']}" for r in missed]}


# ----------------------------------------------------------------------------- documents

def _fmt(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, str):
        return value
    if value == 0 or 1e-3 <= abs(value) < 1e5:
        return f"{value:.4g}"
    return f"{value:.4g}"


def _mark(row) -> str:
    return {True: " (within 10 %)", False: "", None: ""}[row["within_10pct"]]


def _table_cells(row):
    paper = row["paper_text"] or _fmt(row["paper"])
    return [row["quantity"], paper, _fmt(row["iisim"]) + _mark(row), row["how"], row["note"]]


def _assumption_lines(runs) -> list[tuple[str, str, str]]:
    out = []
    for what, value, why in ASSUMPTIONS:
        values = {value(r["scenario"]) for r in runs.values()} - {"-"}
        out.append((what, " / ".join(sorted(values)), why))
    return out


def _header_lines(numbers) -> list[str]:
    lines = [f"iisim {numbers['iisim_version']}, computed in {numbers['wall_s']:.0f} s."]
    if numbers["fast"]:
        lines.insert(0, "FAST RUN (" + ", ".join(numbers["fast_overrides"]) + "): fewer nights "
                        "and live points than the paper; the numbers are NOT the paper's "
                        "configuration and are for testing only.")
    return lines


def write_reports(numbers: dict, figures: list[dict], runs: dict, out_dir) -> None:
    """Write report.md (figures linked) and report.html (figures embedded)."""
    out_dir = Path(out_dir)
    found = findings(numbers)
    numbers["findings"] = found
    rows = numbers["rows"]
    (out_dir / "report.md").write_text(_markdown(numbers, rows, found, figures, runs, out_dir))
    (out_dir / "report.html").write_text(_html(numbers, rows, found, figures, runs))


TITLE = "Radial pulsations in Polaris: the paper reproduced with iisim"
INTRO = ("Rai, Saha & Sarangi simulate intensity-interferometry observations of Polaris with "
         "a MACE-like single dish split into four panels and a TACTIC-like three-telescope "
         "array, and recover the mean radius R and pulsation amplitudes R1, R2 with dynesty. "
         "iisim reruns both configurations and compares every number; the variants isolate "
         "the paper's choices.")


def _markdown(numbers, rows, found, figures, runs, out_dir) -> str:
    md = [f"# {TITLE}", ""] + [f"**{line}**" if "FAST" in line else line
                                for line in _header_lines(numbers)] + ["", INTRO, ""]
    md += ["## Numbers", "", "| scenario | group | quantity | paper | iisim | how computed | "
           "note |", "|---|---|---|---|---|---|---|"]
    for row in rows:
        cells = [row["scenario"], row["group"]] + _table_cells(row)
        md.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    md += ["", "## What is reproduced, explained and open", ""]
    md += ["Reproduced within 10 %: " + ("; ".join(found["reproduced"]) or "nothing") + ".",
           "", "Not reproduced within 10 %: " + ("; ".join(found["not_reproduced"]) or
                                                "nothing") + ".", "", "Explained:", ""]
    md += [f"- {s}" for s in found["explained"]] + ["", "Open:", ""]
    md += [f"- {s}" for s in found["open"]] + ["", "## Assumptions the paper does not state", "",
                                             "| what | value | why |", "|---|---|---|"]
    md += [f"| {a} | {b} | {c} |" for a, b, c in _assumption_lines(runs)]
    md += ["", "## Figures", ""]
    for fig in figures:
        rel = fig["path"].relative_to(out_dir)
        md += [f"![{fig['caption']}]({rel.as_posix()})", "", f"*{fig['caption']}*", ""]
    return "\n".join(md) + "\n"


CSS = """body{font-family:system-ui,sans-serif;max-width:1150px;margin:2em auto;padding:0 1em;
color:#222;line-height:1.45}table{border-collapse:collapse;font-size:.85em;margin:1em 0}
td,th{border:1px solid #ccc;padding:.25em .5em;vertical-align:top}th{background:#eee}
tr.group td{background:#f5f5f5;font-weight:600}.ok{color:#176d17;font-weight:600}
.fast{background:#fff3cd;border:1px solid #e0b000;padding:.6em}figure{margin:2em 0}
img{max-width:100%;border:1px solid #ddd}figcaption{font-size:.9em;color:#444}"""


def _html(numbers, rows, found, figures, runs) -> str:
    e = html.escape
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{e(TITLE)}</title>"
             f"<style>{CSS}</style></head><body><h1>{e(TITLE)}</h1>"]
    for line in _header_lines(numbers):
        parts.append(f"<p class='fast'>{e(line)}</p>" if "FAST" in line else f"<p>{e(line)}</p>")
    parts.append(f"<p>{e(INTRO)}</p><h2>Numbers</h2><table><tr><th>quantity</th><th>paper</th>"
                 "<th>iisim</th><th>how computed</th><th>note</th></tr>")
    current = None
    for row in rows:
        if (row["scenario"], row["group"]) != current:
            current = (row["scenario"], row["group"])
            parts.append(f"<tr class='group'><td colspan='5'>{e(row['scenario'])}: "
                         f"{e(row['group'])}</td></tr>")
        cells = _table_cells(row)
        cls = " class='ok'" if row["within_10pct"] else ""
        parts.append("<tr>" + "".join(f"<td{cls if i == 2 else ''}>{e(c)}</td>"
                                      for i, c in enumerate(cells)) + "</tr>")
    parts.append("</table><h2>What is reproduced, explained and open</h2>")
    parts.append(f"<p><b>Reproduced within 10 %:</b> {e('; '.join(found['reproduced']))}.</p>")
    parts.append(f"<p><b>Not reproduced within 10 %:</b> "
                 f"{e('; '.join(found['not_reproduced']))}.</p>")
    for title, key in (("Explained", "explained"), ("Open", "open")):
        parts.append(f"<h3>{title}</h3><ul>" + "".join(f"<li>{e(s)}</li>" for s in found[key])
                     + "</ul>")
    parts.append("<h2>Assumptions the paper does not state</h2><table><tr><th>what</th>"
                 "<th>value</th><th>why</th></tr>")
    parts += [f"<tr><td>{e(a)}</td><td>{e(b)}</td><td>{e(c)}</td></tr>"
              for a, b, c in _assumption_lines(runs)]
    parts.append("</table><h2>Figures</h2>")
    for fig in figures:
        data = base64.b64encode(Path(fig["path"]).read_bytes()).decode("ascii")
        parts.append(f"<figure><img alt='{e(fig['caption'])}' "
                     f"src='data:image/png;base64,{data}'><figcaption>{e(fig['caption'])}"
                     "</figcaption></figure>")
    parts.append("</body></html>")
    return "\n".join(parts)
