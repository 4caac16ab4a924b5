"""The report page (static HTML, no scripts)."""
from __future__ import annotations

import html


def _e(text) -> str:
    return html.escape("" if text is None else str(text))


def _num(x) -> str:
    if x is None:
        return "—"
    return f"{x:.6g}" if isinstance(x, float) else _e(x)


def render_index(summary: dict) -> str:
    figures = summary["figures"]
    values = summary["values"]
    checks = summary["derivation_checks"]
    parts = [
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>",
        "<title>motility report</title><style>",
        "body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}",
        "table{border-collapse:collapse;width:100%;font-size:.9em}td,th{border:1px solid #ccc;padding:.3em .5em;"
        "vertical-align:top}th{background:#f3f3f3}.ok{color:#060}.bad{color:#b00}"
        "figure{margin:1.5em 0;border-top:1px solid #ddd;padding-top:1em}img{max-width:100%}"
        "figcaption{font-size:.9em;color:#444}code{font-size:.85em}",
        "</style></head><body>",
        "<h1>motility: the thesis' computed figures and numbers, recomputed</h1>",
        f"<p>Built in {_e(summary['seconds'])} s{' (quick mode: coarse grids, short runs)' if summary['quick'] else ''}."
        f" Code version <code>{_e(summary['environment']['code_version'])}</code>.</p>",
        "<h2 id='values'>Published values</h2>",
        "<table><tr><th>quantity</th><th>thesis</th><th>computed</th><th>tolerance</th><th>agrees</th>"
        "<th>method</th><th>second route</th><th>where</th></tr>",
    ]
    for v in values:
        mark = "<span class='ok'>yes</span>" if v["agrees"] else f"<span class='bad'>no</span> {_e(v.get('reason'))}"
        second = f"{_num(v.get('second_value'))} ({_e(v.get('second_method'))})" if v.get("second_value") is not None else "—"
        parts.append(f"<tr><td>{_e(v['description'])}</td><td>{_e(v['published'])} {_e(v['unit'])}</td>"
                     f"<td>{_num(v['computed'])}</td><td>±{_num(v['tolerance'])}</td><td>{mark}</td>"
                     f"<td>{_e(v['method'])}</td><td>{second}</td><td>{_e(v['reference'])}</td></tr>")
    parts.append("</table>")
    parts.append("<h2 id='figures'>Figures</h2>")
    for f in figures:
        if f["status"] == "built":
            parts.append(f"<figure id='{_e(f['id'])}'><h3>{_e(f['id'])}: {_e(f['title'])}</h3>"
                         f"<img src='{_e(f['id'])}.png' alt='{_e(f['title'])}'>"
                         f"<figcaption>{_e(f['caption'])}<br><b>How:</b> {_e(f.get('method'))} "
                         f"<br>Data: <a href='{_e(f['id'])}.json'>{_e(f['id'])}.json</a>, "
                         f"<a href='{_e(f['id'])}.svg'>SVG</a>. {_e(f['seconds'])} s"
                         f"{' (cached)' if f.get('cached') else ''}.</figcaption></figure>")
        else:
            parts.append(f"<figure id='{_e(f['id'])}'><h3>{_e(f['id'])}: <span class='bad'>{_e(f['status'])}</span>"
                         f"</h3><figcaption>{_e(f.get('error', 'no builder yet'))}</figcaption></figure>")
    parts.append("<h2 id='checks'>Derivation checks (sympy)</h2><table><tr><th>model</th><th>check</th>"
                 "<th>identity</th><th>result</th><th>detail</th></tr>")
    for c in checks:
        mark = "<span class='ok'>PASS</span>" if c["passed"] else "<span class='bad'>FAIL</span>"
        parts.append(f"<tr><td>{_e(c['model'])}</td><td>{_e(c['name'])} ({_e(c['reference'])})</td>"
                     f"<td>{_e(c['identity'])}</td><td>{mark}</td><td>{_e(c['detail'])[:400]}</td></tr>")
    parts.append("</table><h2 id='environment'>Environment</h2><table>")
    for k, v in summary["environment"].items():
        parts.append(f"<tr><td>{_e(k)}</td><td>{_e(v)}</td></tr>")
    parts.append("</table></body></html>")
    return "\n".join(parts)
