"""The report page: static HTML and CSS, no scripts, no external resources.

Order (what a reader comes for first):

1. the headline: the thesis' key results (printed number, ours, agreement, link to the
   figure) beside Fig. 3.7;
2. one section per chapter: each figure with its caption, method and the values it shows
   right below it; the chapter's matrix entries and symbolic (closed-form) checks in a
   collapsed ``<details>`` block;
3. the build's environment and timings.

A reference number appears in the column "printed in the thesis" only when the thesis prints
it; a closed form the thesis states and that is evaluated here has its own column
(:data:`reports.registry.SOURCES`).
"""
from __future__ import annotations

import html
import re

from reports.registry import SOURCES

#: the figure shown beside the headline table
HEADLINE_FIGURE = "fig3_7a"

CHAPTERS = {1: "Chapter 1 — crawling: optimal gaits of a discrete crawler",
            2: "Chapter 2 — growth: kinematics of tip growth",
            3: "Chapter 3 — gravitropism: delay models of pendulum, rods and shoots"}

#: the chapter of each model's derivation checks
MODEL_CHAPTER = {"crawler": 1, "growth": 2}

STYLE = """
*{box-sizing:border-box}
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;line-height:1.45;color:#1d1d1d;
 margin:0 auto;max-width:1240px;padding:0 16px 3em}
header{padding:.6em 0 .2em}
h1{font-size:1.45em;margin:.3em 0}
h2{font-size:1.25em;margin:1.6em 0 .5em;border-bottom:2px solid #ddd;padding-bottom:.2em}
h3{font-size:1.02em;margin:.2em 0 .4em}
nav.toc{font-size:.9em;margin:.2em 0 .6em}
nav.toc a{margin-right:1em;white-space:nowrap}
a{color:#0a5aa8}
.meta{font-size:.85em;color:#555;margin:.2em 0}
.scroll{overflow-x:auto;max-width:100%}
table{border-collapse:collapse;font-size:.86em;width:100%}
td,th{border:1px solid #d4d4d4;padding:.22em .45em;vertical-align:top;text-align:left}
th{background:#f2f2f2;font-weight:600}
td.num{font-variant-numeric:tabular-nums;white-space:nowrap}
.ok{color:#116b2e;font-weight:600}.bad{color:#b00020;font-weight:600}.none{color:#888}
#headline .grid{display:grid;grid-template-columns:minmax(0,1.2fr) minmax(0,1fr);gap:18px;align-items:start}
#headline figure{margin:0}
#headline table{font-size:.8em}
#headline td,#headline th{padding:.15em .35em}
img{max-width:100%;height:auto;display:block}
figure.fig{margin:1.4em 0;padding-top:.8em;border-top:1px solid #e2e2e2}
figcaption{font-size:.88em;color:#333;margin-top:.4em}
p,figcaption,summary,h3{overflow-wrap:anywhere}
td{overflow-wrap:break-word}
td.fig{white-space:nowrap}
#headline h2{margin-top:.6em}
.method{font-size:.84em;color:#444;margin:.3em 0}
details{margin:1em 0;border:1px solid #ddd;border-radius:4px;padding:.4em .7em;background:#fafafa}
summary{cursor:pointer;font-weight:600}
code{font-size:.85em}
.error{white-space:pre-wrap;font-size:.8em;color:#b00020}
@media (max-width:820px){#headline .grid{grid-template-columns:minmax(0,1fr)}body{padding:0 10px 2em}
 h1{font-size:1.2em}}
"""


def _e(text) -> str:
    return html.escape("" if text is None else str(text))


def _num(x, digits: int = 6) -> str:
    if x is None:
        return "<span class='none'>—</span>"
    return f"{x:.{digits}g}" if isinstance(x, float) else _e(x)


def figure_label(fid: str) -> str:
    """``fig3_6a`` → ``Fig. 3.6a``."""
    m = re.fullmatch(r"fig(\d+)_(\w+)", fid)
    return f"Fig. {m.group(1)}.{m.group(2)}" if m else fid


def chapter_of_figure(fid: str) -> int:
    """``figN_M`` is chapter N; other registered figures say their chapter in the registry
    (0 for an id neither names nor registers)."""
    m = re.match(r"fig(\d+)_", fid)
    if m:
        return int(m.group(1))
    from reports.registry import FIGURES
    spec = FIGURES.get(fid)
    return spec.chapter if spec is not None and spec.chapter is not None else 0


def chapter_of_value(row: dict) -> int:
    """The chapter of a value: that of its figure, else the first equation number it cites."""
    if row.get("figure"):
        return chapter_of_figure(row["figure"])
    m = re.search(r"\(([1-9AB])\.", row.get("reference", "") + " " + row.get("description", ""))
    if not m:
        return 3
    return {"A": 1, "B": 3}.get(m.group(1), int(m.group(1)) if m.group(1).isdigit() else 3)


def _unit(row) -> str:
    return f" {_e(row['unit'])}" if row.get("unit") else ""


def _agreement(row, short: bool = False) -> str:
    if row.get("status") == "failed":
        return f"<span class='bad'>FAILED</span> {_e(row.get('error'))}"
    if row["agrees"]:
        tolerance = f"±{_num(row['tolerance'])}"
        return (f"<span class='ok' title='{tolerance}'>yes</span>" if short
                else f"<span class='ok'>yes</span> ({tolerance})")
    return f"<span class='bad'>no</span> {_e(row.get('reason'))}"


def _reference_cells(row) -> str:
    return (f"<td class='num'>{_num(row.get('printed_in_thesis'))}{_unit(row) if row.get('printed_in_thesis') else ''}</td>"
            f"<td class='num'>{_num(row.get('closed_form_evaluated'))}"
            f"{_unit(row) if row.get('closed_form_evaluated') else ''}</td>")


def _ours(row) -> str:
    return f"<td class='num'>{_num(row.get('computed'))}{_unit(row) if row.get('computed') is not None else ''}</td>"


def _value_header(with_figure: bool, with_method: bool) -> str:
    cells = ["quantity", SOURCES["printed"], SOURCES["closed_form"], "ours", "agrees"]
    if with_method:
        cells += ["method", "second route"]
    if with_figure:
        cells.append("figure")
    return "<tr>" + "".join(f"<th>{c}</th>" for c in cells) + "</tr>"


def _value_row(row, *, with_figure: bool, with_method: bool, present=frozenset(), short: bool = False) -> str:
    if short:   # the headline: its short label, the description as a tooltip
        cells = f"<td title='{_e(row['description'])}'>{_e(row.get('headline') or row['description'])}</td>"
    else:
        cells = f"<td>{_e(row['description'])} <span class='meta'>{_e(row['reference'])}</span></td>"
    cells += _reference_cells(row) + _ours(row) + f"<td>{_agreement(row, short)}</td>"
    if with_method:
        second = (f"{_num(row.get('second_value'))} ({_e(row.get('second_method'))})"
                  if row.get("second_value") is not None else _num(None))
        note = f"<br><span class='meta'>{_e(row['note'])}</span>" if row.get("note") else ""
        cells += f"<td>{_e(row.get('method'))}{note}</td><td>{second}</td>"
    if with_figure:
        fid = row.get("figure")
        if fid in present:
            cells += f"<td class='fig'><a href='#{_e(fid)}'>{figure_label(fid)}</a></td>"
        else:   # not in this build (``--only``): named, not linked
            cells += f"<td class='fig'>{figure_label(fid) if fid else _num(None)}</td>"
    return f"<tr id='value-{_e(row['id'])}'>{cells}</tr>"


def value_table(rows, *, with_figure: bool = False, with_method: bool = True, present=frozenset(),
                short: bool = False) -> str:
    """Values with the two reference columns; ``present``: figure ids on the page (linked);
    ``short``: the headline's short labels."""
    body = "".join(_value_row(r, with_figure=with_figure, with_method=with_method, present=present, short=short)
                   for r in rows)
    return (f"<div class='scroll'><table>{_value_header(with_figure, with_method)}{body}</table></div>")


def _image(fid: str, alt: str) -> str:
    return f"<img src='{_e(fid)}.png' alt='{_e(alt)}'>"


def _figure(f: dict, values: list[dict]) -> str:
    fid = f["id"]
    head = f"<h3>{figure_label(fid)}: {_e(f.get('title'))}</h3>"
    if f["status"] != "built":
        return (f"<figure class='fig' id='{_e(fid)}'>{head}<p class='bad'>{_e(f['status'])}</p>"
                f"<p class='error'>{_e(f.get('error', 'no builder'))}</p></figure>")
    own = value_table(values, with_method=True) if values else ""
    # a quick build draws no SVG
    svg = f", <a href='{_e(fid)}.svg'>SVG</a>" if "svg" in f.get("images", ("svg",)) else ""
    return (f"<figure class='fig' id='{_e(fid)}'>{head}{_image(fid, f.get('title'))}"
            f"<figcaption>{_e(f['caption'])}</figcaption>"
            f"<p class='method'><b>Method.</b> {_e(f.get('method'))} <span class='meta'>Data: "
            f"<a href='{_e(fid)}.json'>{_e(fid)}.json</a>{svg}; "
            f"{_e(f['seconds'])} s{' (cached)' if f.get('cached') else ''}.</span></p>{own}</figure>")


def _checks_table(checks) -> str:
    rows = "".join(
        f"<tr><td>{_e(c['model'])}</td><td>{_e(c['name'])} <span class='meta'>{_e(c['reference'])}</span></td>"
        f"<td>{_e(c['identity'])}</td><td>{'<span class=ok>pass</span>' if c['passed'] else '<span class=bad>FAIL</span>'}"
        f"</td><td>{_e(str(c.get('detail', ''))[:300])}</td></tr>" for c in checks)
    return ("<div class='scroll'><table><tr><th>model</th><th>check</th><th>identity</th><th>result</th>"
            f"<th>detail</th></tr>{rows}</table></div>")


def _headline(values, figures) -> str:
    rows = [v for v in values if v.get("headline")]
    present = {f["id"] for f in figures}
    fig = next((f for f in figures if f["id"] == HEADLINE_FIGURE), None)
    if fig is not None and fig["status"] == "built":
        picture = (f"<figure id='headline-figure'>{_image(fig['id'], fig.get('title'))}"
                   f"<figcaption><a href='#{_e(fig['id'])}'>{figure_label(fig['id'])}</a>: "
                   f"{_e(fig['caption'])}</figcaption></figure>")
    else:
        picture = (f"<figure id='headline-figure'><p class='bad'>{figure_label(HEADLINE_FIGURE)} not built: "
                   f"{_e((fig or {}).get('error', 'missing'))}</p></figure>")
    counts = []
    for source, what in (("printed", "numbers printed in the thesis"),
                         ("closed_form", "closed forms of the thesis, evaluated")):
        group = [v for v in rows if v.get("source", "printed") == source]
        if group:
            counts.append(f"{sum(1 for v in group if v['agrees'])} of {len(group)} {what}")
    return ("<section id='headline'><h2>Key results of the thesis, recomputed</h2>"
            f"<p class='meta'>Ours agree with {' and '.join(counts)}, at the tolerance the reference's digits "
            "imply. Each links to its figure; methods and second routes are given there.</p>"
            f"<div class='grid'><div>{value_table(rows, with_figure=True, with_method=False, present=present, short=True)}</div>"
            f"{picture}</div></section>")


def _chapter(number, figures, values, checks) -> str:
    by_figure: dict[str, list] = {}
    loose = []
    for v in values:
        (by_figure.setdefault(v["figure"], []) if v.get("figure") else loose).append(v)
    parts = [f"<section id='chapter{number}'><h2>{_e(CHAPTERS.get(number, f'Chapter {number}'))}</h2>"]
    for f in figures:
        parts.append(_figure(f, by_figure.pop(f["id"], [])))
    for orphans in by_figure.values():   # a value naming a figure that was not built here
        loose.extend(orphans)
    if loose or checks:
        passed = sum(c["passed"] for c in checks)
        summary = []
        if loose:
            summary.append(f"{len(loose)} value(s) without a figure ({sum(v['agrees'] for v in loose)} agree)")
        if checks:
            summary.append(f"{len(checks)} symbolic derivation check(s) ({passed} pass)")
        parts.append(f"<details id='chapter{number}-details'><summary>Matrix entries and closed-form checks: "
                     f"{'; '.join(summary)}</summary>")
        if loose:
            parts.append(value_table(loose, with_method=True))
        if checks:
            parts.append("<h3>Derivation checks (sympy)</h3>" + _checks_table(checks))
        parts.append("</details>")
    parts.append("</section>")
    return "".join(parts)


def _environment(summary) -> str:
    env = "".join(f"<tr><td>{_e(k)}</td><td>{_e(v)}</td></tr>" for k, v in summary["environment"].items())
    timing_rows = [("figure", f["id"], f.get("seconds"), f.get("cached")) for f in summary["figures"]]
    timing_rows += [("value", v["id"], v.get("seconds"), v.get("cached")) for v in summary["values"]]
    slowest = sorted(timing_rows, key=lambda r: -(r[2] or 0.0))
    timings = "".join(f"<tr><td>{k}</td><td>{_e(i)}</td><td class='num'>{_num(s)}</td>"
                      f"<td>{'cached' if c else ''}</td></tr>" for k, i, s, c in slowest)
    return ("<section id='environment'><h2>Environment and timings</h2>"
            f"<p class='meta'>Whole build {_e(summary['seconds'])} s"
            f"{' (quick mode: coarse grids, short runs)' if summary['quick'] else ''}.</p>"
            f"<div class='scroll'><table>{env}</table></div>"
            "<details><summary>Time per figure and value (slowest first)</summary><div class='scroll'><table>"
            f"<tr><th>kind</th><th>id</th><th>seconds</th><th></th></tr>{timings}</table></div></details></section>")


#: what the page says of a quick build (``motility report --quick``)
QUICK_NOTE = (" (quick mode: coarse grids and short runs; PNG drawings without their SVG; the "
              "models' derivation checks not run, the full build runs them)")


def render_index(summary: dict) -> str:
    """The whole page from the build summary (``report.json``)."""
    figures = summary["figures"]
    values = summary["values"]
    checks = summary["derivation_checks"]
    chapters = sorted({chapter_of_figure(f["id"]) for f in figures} | {chapter_of_value(v) for v in values}
                      | {MODEL_CHAPTER.get(c["model"], 3) for c in checks})
    toc = " ".join(f"<a href='#chapter{n}'>{_e(CHAPTERS.get(n, f'Chapter {n}').split(' — ')[0])}</a>"
                  for n in chapters)
    failed = [f["id"] for f in figures if f["status"] == "failed"] + [v["id"] for v in values
                                                                      if v.get("status") == "failed"]
    warning = (f"<p class='bad'>Not computed (the build fails): {_e(', '.join(failed))}</p>" if failed else "")
    parts = [
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>",
        "<meta name='viewport' content='width=device-width, initial-scale=1'>",
        f"<title>motility report</title><style>{STYLE}</style></head><body>",
        "<header><h1>motility: the thesis' computed figures and numbers, recomputed</h1>",
        f"<nav class='toc'><a href='#headline'>Key results</a> {toc} <a href='#environment'>Environment and "
        "timings</a></nav>",
        f"<p class='meta'>Built in {_e(summary['seconds'])} s"
        f"{QUICK_NOTE if summary['quick'] else ''}; code version "
        f"<code>{_e(summary['environment']['code_version'])}</code>.</p>{warning}</header>",
        _headline(values, figures),
    ]
    for n in chapters:
        parts.append(_chapter(n, [f for f in figures if chapter_of_figure(f["id"]) == n],
                              [v for v in values if chapter_of_value(v) == n],
                              [c for c in checks if MODEL_CHAPTER.get(c["model"], 3) == n]))
    parts.append(_environment(summary))
    parts.append("</body></html>")
    return "\n".join(parts)
