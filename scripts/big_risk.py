#!/usr/bin/env python3
"""Writes the 1000 x 1000 benchmark of BENCHMARKS.md section 10 into DIR: big.map (a MovingAI
grid, 5 % obstacles, corners free), risk.pgm (150 minefield blobs) and dense.pgm (a smooth risk
over nearly every cell). Seeded, so the files are the same on every run.

    python3 scripts/big_risk.py DIR
"""
import math
import os
import random
import sys

W = H = 1000
out = sys.argv[1]
os.makedirs(out, exist_ok=True)
random.seed(1)
rows = []
for y in range(H):
    rows.append("".join(
        "@" if random.random() < 0.05 and not (x < 3 and y < 3) and not (x > W - 4 and y > H - 4) else "."
        for x in range(W)))
with open(os.path.join(out, "big.map"), "w") as f:
    f.write("type octile\nheight %d\nwidth %d\nmap\n" % (H, W) + "\n".join(rows) + "\n")
px = bytearray(W * H)
blobs = [(random.uniform(0, W), random.uniform(0, H), random.uniform(10, 60)) for _ in range(150)]
for cx, cy, r in blobs:
    for y in range(max(0, int(cy - r)), min(H, int(cy + r) + 1)):
        for x in range(max(0, int(cx - r)), min(W, int(cx + r) + 1)):
            d = math.hypot(x - cx, y - cy)
            if d < r and random.random() < 0.08:
                px[y * W + x] = max(px[y * W + x], int(255 * (1 - d / r)))
with open(os.path.join(out, "risk.pgm"), "wb") as f:
    f.write(b"P5 %d %d 255\n" % (W, H) + bytes(px))
dense = bytearray(W * H)
for y in range(H):
    for x in range(W):
        v = 0.5 + 0.5 * math.sin(x / 37.0) * math.cos(y / 53.0)
        dense[y * W + x] = int(255 * v * v)
with open(os.path.join(out, "dense.pgm"), "wb") as f:
    f.write(b"P5 %d %d 255\n" % (W, H) + bytes(dense))
