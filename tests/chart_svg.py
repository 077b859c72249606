#!/usr/bin/env python3
"""chart_svg.py CSV SVG TITLE - log-log chart of RMSE against seconds, one line per method."""
import csv
import math
import sys

rows = list(csv.DictReader(open(sys.argv[1])))
methods = []
for r in rows:
    if r['method'] not in methods:
        methods.append(r['method'])
pts = [(float(r['seconds']), float(r['rmse'])) for r in rows if float(r['seconds']) > 0 and float(r['rmse']) > 0]
x0, x1 = math.log10(min(p[0] for p in pts)), math.log10(max(p[0] for p in pts))
y0, y1 = math.log10(min(p[1] for p in pts)), math.log10(max(p[1] for p in pts))
x0, x1, y0, y1 = math.floor(x0), math.ceil(x1), math.floor(y0), math.ceil(y1)
W, H, L, B = 640, 420, 70, 50
colours = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b']


def px(x, y):
    return (L + (math.log10(x) - x0) / (x1 - x0) * (W - L - 150),
            H - B - (math.log10(y) - y0) / (y1 - y0) * (H - B - 40))


out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
       f'<rect width="{W}" height="{H}" fill="white"/>',
       f'<text x="{L}" y="20" font-size="14">{sys.argv[3]}</text>']
for e in range(x0, x1 + 1):
    X, _ = px(10 ** e, 10 ** y0)
    out.append(f'<line x1="{X}" y1="40" x2="{X}" y2="{H - B}" stroke="#ddd"/>')
    out.append(f'<text x="{X}" y="{H - B + 16}" text-anchor="middle">1e{e} s</text>')
for e in range(y0, y1 + 1):
    _, Y = px(10 ** x0, 10 ** e)
    out.append(f'<line x1="{L}" y1="{Y}" x2="{W - 150}" y2="{Y}" stroke="#ddd"/>')
    out.append(f'<text x="{L - 6}" y="{Y + 4}" text-anchor="end">1e{e}</text>')
out.append(f'<text x="{(W - 150 + L) / 2}" y="{H - 10}" text-anchor="middle">render time</text>')
out.append(f'<text x="16" y="{H / 2}" transform="rotate(-90 16 {H / 2})" text-anchor="middle">RMSE</text>')
for k, m in enumerate(methods):
    c = colours[k % len(colours)]
    p = [px(float(r['seconds']), float(r['rmse'])) for r in rows
         if r['method'] == m and float(r['seconds']) > 0 and float(r['rmse']) > 0]
    if p:
        out.append('<polyline fill="none" stroke="%s" stroke-width="2" points="%s"/>' %
                   (c, ' '.join(f'{a:.1f},{b:.1f}' for a, b in p)))
        out += [f'<circle cx="{a:.1f}" cy="{b:.1f}" r="3" fill="{c}"/>' for a, b in p]
    out.append(f'<text x="{W - 140}" y="{60 + 18 * k}" fill="{c}">{m}</text>')
out.append('</svg>')
open(sys.argv[2], 'w').write('\n'.join(out) + '\n')
