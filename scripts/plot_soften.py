#!/usr/bin/env python3
"""Plots the soft-IK curve as ikd answers it: docs/soften-curve.svg.

Runs a real `ik batch` for targets along a ray from the root, once rigid
(no --soften) and once per soften value, against a live ikd (--server, or an
ikd this script starts on an ephemeral loopback port and stops), and draws the
end effector's distance from the root against the target's distance, both in
units of the limb's total length s = upper + lower. Standard library only.

Usage: scripts/plot_soften.py [--server HOST:PORT] [--ik build/client/ik]
                              [--ikd build/server/ikd]
                              [--out docs/soften-curve.svg]
"""

import argparse
import csv
import io
import math
import os
import re
import subprocess
import sys
import tempfile

UPPER = 1.0
LOWER = 1.0
TOTAL = UPPER + LOWER
SOFTEN_VALUES = [0.05, 0.15, 0.3, 0.6, 1.0]
COLOURS = ["#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#1f78b4"]
TARGETS = [TOTAL * 1.4 * i / 280 for i in range(281)]  # 0 .. 1.4 s
# The ray's direction (not along an axis, so nothing is special about it).
DIRECTION = (math.cos(0.6), math.sin(0.6))


def start_ikd(ikd):
    """Starts ikd on 127.0.0.1:0; returns (process, address)."""
    process = subprocess.Popen(
        [ikd, "--listen", "127.0.0.1:0", "--metrics-listen", ""],
        stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
    for _ in range(50):
        line = process.stderr.readline()
        if not line:
            break
        match = re.search(r"grpc=(127\.0\.0\.1:\d+)", line)
        if match:
            return process, match.group(1)
    process.kill()
    sys.exit("plot_soften: ikd did not report its address")


def end_distances(ik, server, soften):
    """|end - root| for each target of TARGETS, from `ik batch`."""
    with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
        f.write("x,y\n")
        for d in TARGETS:
            f.write(f"{d * DIRECTION[0]!r},{d * DIRECTION[1]!r}\n")
        path = f.name
    try:
        args = [ik, "batch", "--server", server, "--upper", repr(UPPER),
                "--lower", repr(LOWER), "--in", path, "--out", "-"]
        if soften is not None:
            args += ["--soften", repr(soften)]
        result = subprocess.run(args, capture_output=True, text=True,
                                timeout=60, check=False)
    finally:
        os.unlink(path)
    if result.returncode != 0:
        sys.exit(f"plot_soften: ik batch failed: {result.stderr.strip()}")
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    if len(rows) != len(TARGETS):
        sys.exit("plot_soften: ik batch answered "
                 f"{len(rows)} of {len(TARGETS)} targets")
    return [math.hypot(float(r["end_x"]), float(r["end_y"])) for r in rows]


def svg(curves):
    """The plot as SVG text; curves = [(label, colour, dash, ys)]."""
    width, height = 640, 440
    left, right, top, bottom = 60, 170, 20, 50
    plot_w, plot_h = width - left - right, height - top - bottom
    x_max, y_max = 1.4, 1.1

    def px(x):
        return left + plot_w * x / x_max

    def py(y):
        return top + plot_h * (1 - y / y_max)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" '
           f'height="{height}" viewBox="0 0 {width} {height}" '
           'font-family="sans-serif" font-size="12">',
           f'<rect width="{width}" height="{height}" fill="white"/>']
    for i in range(8):  # grid and ticks every 0.2 s
        x = 0.2 * i
        out.append(f'<line x1="{px(x):.1f}" y1="{py(0):.1f}" '
                   f'x2="{px(x):.1f}" y2="{py(y_max):.1f}" stroke="#eee"/>')
        out.append(f'<text x="{px(x):.1f}" y="{py(0) + 16:.1f}" '
                   f'text-anchor="middle">{x:.1f}</text>')
    for i in range(6):
        y = 0.2 * i
        out.append(f'<line x1="{px(0):.1f}" y1="{py(y):.1f}" '
                   f'x2="{px(x_max):.1f}" y2="{py(y):.1f}" stroke="#eee"/>')
        out.append(f'<text x="{px(0) - 6:.1f}" y="{py(y) + 4:.1f}" '
                   f'text-anchor="end">{y:.1f}</text>')
    out.append(f'<rect x="{left}" y="{top}" width="{plot_w}" '
               f'height="{plot_h}" fill="none" stroke="#444"/>')
    out.append(f'<text x="{left + plot_w / 2:.1f}" y="{height - 12}" '
               'text-anchor="middle">target distance d / s</text>')
    out.append(f'<text transform="translate(16 {top + plot_h / 2:.1f}) '
               'rotate(-90)" text-anchor="middle">end distance / s</text>')
    for n, (label, colour, dash, ys) in enumerate(curves):
        points = " ".join(f"{px(d / TOTAL):.2f},{py(y / TOTAL):.2f}"
                          for d, y in zip(TARGETS, ys))
        dash_attr = f' stroke-dasharray="{dash}"' if dash else ""
        out.append(f'<polyline points="{points}" fill="none" '
                   f'stroke="{colour}" stroke-width="2"{dash_attr}/>')
        ly = top + 16 + 20 * n
        lx = left + plot_w + 14
        out.append(f'<line x1="{lx}" y1="{ly - 4}" x2="{lx + 24}" '
                   f'y2="{ly - 4}" stroke="{colour}" stroke-width="2"'
                   f'{dash_attr}/>')
        out.append(f'<text x="{lx + 30}" y="{ly}">{label}</text>')
    out.append(f'<text x="{left + plot_w + 14}" y="{top + 16 + 20 * len(curves) + 10}" '
               'font-size="10" fill="#555">ik batch, upper = lower</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", help="a live ikd; default: start one")
    parser.add_argument("--ik", default=os.path.join(root, "build/client/ik"))
    parser.add_argument("--ikd",
                        default=os.path.join(root, "build/server/ikd"))
    parser.add_argument("--out",
                        default=os.path.join(root, "docs/soften-curve.svg"))
    args = parser.parse_args()
    process = None
    server = args.server
    if server is None:
        process, server = start_ikd(args.ikd)
    try:
        curves = [("rigid (soften 0)", "#000000", "6,4",
                   end_distances(args.ik, server, None))]
        for soften, colour in zip(SOFTEN_VALUES, COLOURS):
            curves.append((f"soften {soften:g}", colour, None,
                           end_distances(args.ik, server, soften)))
    finally:
        if process is not None:
            process.terminate()
            process.wait(timeout=15)
    with open(args.out, "w", encoding="utf-8") as f:
        f.write(svg(curves))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
