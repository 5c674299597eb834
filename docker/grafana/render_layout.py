#!/usr/bin/env python3
"""Draws the ikd Grafana dashboard's layout (panels at their gridPos, with
titles and queries) as an SVG, for docs/operations.md: no Grafana runs here.

    python3 docker/grafana/render_layout.py > docs/dashboard-layout.svg
"""
import json
import pathlib
import sys
from xml.sax.saxutils import escape

CELL_W, CELL_H, PAD = 40, 22, 4  # pixels per grid column / row
dashboard = json.loads(
    (pathlib.Path(__file__).parent / "dashboards" / "ikd.json").read_text())
panels = dashboard["panels"]
rows = max(p["gridPos"]["y"] + p["gridPos"]["h"] for p in panels)
width, height = 24 * CELL_W, rows * CELL_H + 40
out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" '
       f'height="{height}" font-family="sans-serif">',
       f'<rect width="{width}" height="{height}" fill="#111217"/>',
       f'<text x="8" y="24" fill="#d8d9da" font-size="16">Grafana: '
       f'{escape(dashboard["title"])} (layout)</text>']
for p in panels:
    g = p["gridPos"]
    x, y = g["x"] * CELL_W + PAD, g["y"] * CELL_H + 36
    w, h = g["w"] * CELL_W - 2 * PAD, g["h"] * CELL_H - PAD
    title = escape(p.get("title", ""))
    if p["type"] == "row":
        out.append(f'<text x="{x}" y="{y + 16}" fill="#6e9fff" '
                   f'font-size="14" font-weight="bold">{title}</text>')
        continue
    out.append(f'<rect x="{x}" y="{y}" width="{w}" height="{h}" rx="4" '
               f'fill="#181b1f" stroke="#2c3235"/>')
    out.append(f'<text x="{x + 8}" y="{y + 18}" fill="#d8d9da" '
               f'font-size="13">{title} ({p["type"]})</text>')
    for i, target in enumerate(p.get("targets", [])[:4]):
        expr = escape(target.get("expr", "")[: w // 7])
        out.append(f'<text x="{x + 8}" y="{y + 40 + 16 * i}" fill="#8e8e8e" '
                   f'font-size="10" font-family="monospace">{expr}</text>')
out.append("</svg>")
sys.stdout.write("\n".join(out) + "\n")
