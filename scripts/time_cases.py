#!/usr/bin/env python3
"""Writes the inputs of the time-limit benchmark (BENCHMARKS.md, "Time limits on large inputs")
into DIR, and prints each case's command. The big grids are generated here rather than stored
in the repository; every file is the same on every run.

    python3 scripts/time_cases.py DIR [KSURV]

Cases (the limit is the one the benchmark uses):
  vdisc-1000     variable-disc traps (mean radius 3) on an open 1000 x 1000 grid, 2 s
  andorra-0.2    docs/examples/andorra.json densified to a vertex every 0.2 m, 5 s
  monaco-0.2     docs/examples/monaco.json densified to a vertex every 0.2 m, 5 s
  robots-1e5     docs/demo-problem.json with --robots 100000, 5 s
  ros-2048       a 2048 x 2048 ROS map (1 % obstacles), 2 s
  disc100-2048   an open 2048 x 2048 grid, disc radius 100, 2 s
  mc-2048        eval --method monte-carlo of 2 048 straight paths on a 2048 x 2048 grid, 2 s
  eval-1024      the default eval of 1 024 straight paths on a 1024 x 1024 grid, radius 10, 2 s
  pairs-24       24 distinct start/goal pairs on the demo map, 2 s and 3 s
"""
import json
import os
import random
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def movingai(path, w, h, blocked=lambda x, y: False):
    with open(path, "w") as f:
        f.write("type octile\nheight %d\nwidth %d\nmap\n" % (h, w))
        for y in range(h):
            f.write("".join("@" if blocked(x, y) else "." for x in range(w)) + "\n")


def dump(path, value):
    with open(path, "w") as f:
        json.dump(value, f)


def main():
    out = sys.argv[1]
    ksurv = sys.argv[2] if len(sys.argv) > 2 else "ksurv"
    os.makedirs(out, exist_ok=True)
    cmds = []

    movingai(os.path.join(out, "open1000.map"), 1000, 1000)
    dump(os.path.join(out, "vdisc-1000.json"), {
        "map": {"movingai": "open1000.map"},
        "traps": {"model": "variable-disc", "mean_radius": 3, "p": 0.0005},
        "robots": {"count": 5, "start": [0, 0], "goal": [999, 999]},
        "k": 1})
    cmds.append(("vdisc-1000", 2, ["plan", "vdisc-1000.json"]))

    for name in ("andorra", "monaco"):
        with open(os.path.join(ROOT, "docs", "examples", name + ".json")) as f:
            p = json.load(f)
        p["map"]["osm"] = os.path.join(ROOT, "docs", "examples", p["map"]["osm"])
        p["map"]["spacing"] = 0.2
        dump(os.path.join(out, name + "-0.2.json"), p)
        cmds.append((name + "-0.2", 5, ["plan", name + "-0.2.json"]))

    demo = os.path.join(ROOT, "docs", "demo-problem.json")
    cmds.append(("robots-1e5", 5, ["plan", demo, "--robots", "100000"]))

    # ROS: a 2048 x 2048 PGM (1 % obstacles, seeded), 0.05 m cells.
    random.seed(1)
    n = 2048
    px = bytearray(254 if random.random() >= 0.01 else 0 for _ in range(n * n))
    for y in range(3):
        for x in range(3):
            px[y * n + x] = 254
            px[(n - 1 - y) * n + (n - 1 - x)] = 254
    with open(os.path.join(out, "ros2048.pgm"), "wb") as f:
        f.write(b"P5 %d %d 255\n" % (n, n) + bytes(px))
    with open(os.path.join(out, "ros2048.yaml"), "w") as f:
        f.write("image: ros2048.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\n"
                "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    top = (n - 0.5) * 0.05
    dump(os.path.join(out, "ros-2048.json"), {
        "map": {"ros": "ros2048.yaml"},
        "traps": {"model": "disc", "radius": 0.25, "p": 0.004},
        "robots": {"count": 5, "start": [0.025, top], "goal": [top, 0.025]},
        "k": 1})
    cmds.append(("ros-2048", 2, ["plan", "ros-2048.json"]))

    movingai(os.path.join(out, "open2048.map"), 2048, 2048)
    dump(os.path.join(out, "disc100-2048.json"), {
        "map": {"movingai": "open2048.map"},
        "traps": {"model": "disc", "radius": 100, "p": 1e-5},
        "robots": {"count": 5, "start": [0, 0], "goal": [2047, 2047]},
        "k": 1})
    cmds.append(("disc100-2048", 2, ["plan", "disc100-2048.json"]))

    # Straight paths: robot i runs along row i (ids are row-major on an open grid).
    for name, size, count, radius, p, extra in (
            ("mc-2048", 2048, 2048, 5, 1e-4, ["--method", "monte-carlo"]),
            ("eval-1024", 1024, 1024, 10, 1e-4, [])):
        mapname = "open%d.map" % size
        if not os.path.exists(os.path.join(out, mapname)):
            movingai(os.path.join(out, mapname), size, size)
        rows = [(i * size) // count for i in range(count)]
        dump(os.path.join(out, name + ".json"), {
            "map": {"movingai": mapname},
            "traps": {"model": "disc", "radius": radius, "p": p},
            "robots": [{"start": [0, y], "goal": [size - 1, y]} for y in rows],
            "k": count // 2})
        with open(os.path.join(out, name + "-paths.json"), "w") as f:
            f.write('{"paths": [')
            for i, y in enumerate(rows):
                f.write(("," if i else "") + "[" + ",".join(str(y * size + x) for x in range(size)) + "]")
            f.write("]}\n")
        cmds.append((name, 2, ["eval", name + ".json", name + "-paths.json"] + extra))

    random.seed(24)
    free = [(x, y) for y, row in enumerate(json.load(open(demo))["map"]["grid"])
            for x, c in enumerate(row) if c == "."]
    robots = []
    while len(robots) < 24:
        s, g = random.sample(free, 2)
        if {"start": list(s), "goal": list(g)} not in robots:
            robots.append({"start": list(s), "goal": list(g)})
    p = json.load(open(demo))
    p["robots"] = robots
    dump(os.path.join(out, "pairs-24.json"), p)
    cmds.append(("pairs-24", 2, ["plan", "pairs-24.json"]))
    cmds.append(("pairs-24", 3, ["plan", "pairs-24.json"]))

    for name, limit, args in cmds:
        print("%s\t%s\t%s %s --time-limit %s --out /dev/null" % (
            name, limit, ksurv, " ".join(args), limit))


main()
