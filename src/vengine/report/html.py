"""The report page: one self-contained HTML file (plotly.js inlined, works offline)."""

from __future__ import annotations

import html
from collections.abc import Sequence

from vengine.report.sections import Section

_CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;margin:0;color:#222;
background:#fff}
header{background:#1f3b57;color:#fff;padding:14px 24px}
header h1{margin:0;font-size:20px} header p{margin:4px 0 0;font-size:13px;opacity:.85}
nav{padding:8px 24px;border-bottom:1px solid #ddd;font-size:13px}
nav a{margin-right:14px;color:#1f3b57}
main{padding:0 24px 40px;max-width:1200px}
section{margin-top:22px} h2{border-bottom:2px solid #1f3b57;padding-bottom:3px;font-size:18px}
h3{font-size:15px;margin:14px 0 6px}
table{border-collapse:collapse;font-size:13px;margin:6px 0}
th,td{border:1px solid #ccc;padding:3px 8px;text-align:left;vertical-align:top}
table.kv th{background:#f2f5f8;font-weight:600;white-space:nowrap}
table.grid thead th{background:#f2f5f8}
.figure{margin:10px 0 18px;border:1px solid #eee}
.figure p{font-size:12px;margin:2px 8px;color:#666}
.note{color:#555;font-style:italic} .error{color:#a00}
"""


def _plotly_js() -> str:
    from plotly.offline import get_plotlyjs

    return get_plotlyjs()


def figure_div(fig, div_id: str) -> str:
    """A plotly figure as a ``<div>`` and its ``Plotly.newPlot`` script (no plotly.js)."""
    import plotly.io as pio

    return pio.to_html(fig, full_html=False, include_plotlyjs=False, div_id=div_id,
                       config={"displaylogo": False, "responsive": True})


def render_page(title: str, subtitle: str, sections: Sequence[Section],
                png_names: dict[str, str] | None = None) -> str:
    """The whole page. ``png_names``: figure name → PNG file name written beside it."""
    esc = html.escape
    nav = "".join(f'<a href="#{esc(s.id)}">{esc(s.title)}</a>' for s in sections)
    parts = []
    for s in sections:
        body = [f'<section id="{esc(s.id)}" class="report-section">', f"<h2>{esc(s.title)}</h2>"]
        if s.error:
            body.append(f"<p class='error'>not shown: {esc(s.error)}</p>")
        body.extend(s.html)
        for f in s.figures:
            png = (png_names or {}).get(f.name)
            cap = f"<p>PNG: {esc(png)}</p>" if png else ""
            body.append(f'<div class="figure" data-name="{esc(f.name)}">'
                        f"{figure_div(f.plotly, 'fig-' + f.name)}{cap}</div>")
        body.append("</section>")
        parts.append("\n".join(body))
    return (
        "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
        "<meta name='viewport' content='width=device-width, initial-scale=1'>"
        f"<title>{esc(title)}</title><style>{_CSS}</style>"
        f"<script type='text/javascript'>{_plotly_js()}</script></head><body>"
        f"<header><h1>{esc(title)}</h1><p>{esc(subtitle)}</p></header>"
        f"<nav>{nav}</nav><main>\n" + "\n".join(parts) + "\n</main></body></html>\n")
