#!/usr/bin/python3
"""Overlay of the two executed paths of custom_factor (OUT/baseline, OUT/keep_clear).

Usage:  /usr/bin/python3 compare_paths.py OUT --point X Y --radius R [--output FILE]

Reads the riskplan run directories' run.json, fields/grid.json, fields/true_hazard.csv,
fields/sdf.csv and executed.csv (the run-directory contract in riskplan's plot_run.py) and
writes OUT/comparison.png: true-hazard level sets (dashed at g = alpha), obstacles, the
keep-clear disc, both executed paths, start and goal, and each path's closest approach to
the point in the legend. Exit status 0, 2 for a missing or malformed file, 3 without
matplotlib/numpy.
"""

import argparse
import csv
import json
import os
import sys

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle
except ImportError as error:  # pragma: no cover - depends on the interpreter
    sys.stderr.write("compare_paths.py: %s; use /usr/bin/python3 with python3-matplotlib\n" % error)
    sys.exit(3)

RUNS = (("baseline", "without the term", "#1f77b4"), ("keep_clear", "with keep-clear", "#d62728"))


def fail(message):
    sys.stderr.write("compare_paths.py: error: %s\n" % message)
    sys.exit(2)


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as error:
        fail("%s: %s" % (path, error))


def read_field(path):
    try:
        return np.loadtxt(path, delimiter=",", ndmin=2)
    except (OSError, ValueError) as error:
        fail("%s: %s" % (path, error))


def read_path(path):
    try:
        with open(path, newline="") as f:
            rows = [row for row in csv.DictReader(f) if row]
        return np.array([[float(r["x"]), float(r["y"])] for r in rows])
    except (OSError, KeyError, ValueError) as error:
        fail("%s: %s" % (path, error))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out")
    parser.add_argument("--point", nargs=2, type=float, required=True, metavar=("X", "Y"))
    parser.add_argument("--radius", type=float, required=True)
    parser.add_argument("--output")
    args = parser.parse_args()

    first = os.path.join(args.out, RUNS[0][0])
    run = read_json(os.path.join(first, "run.json"))
    grid = read_json(os.path.join(first, "fields", "grid.json"))
    hazard = read_field(os.path.join(first, "fields", "true_hazard.csv"))
    sdf = read_field(os.path.join(first, "fields", "sdf.csv"))
    xs = grid["x0"] + grid["dx"] * np.arange(grid["nx"])
    ys = grid["y0"] + grid["dx"] * np.arange(grid["ny"])
    point = np.array(args.point)

    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    ax.contourf(xs, ys, sdf, levels=[-1e9, 0.0], colors=["0.18"])
    top = max(float(hazard.max()), 1e-9)
    ax.contour(xs, ys, hazard, levels=np.linspace(0.1 * top, top, 8), colors="0.65",
               linewidths=0.6)
    alpha = float(run["alpha"])
    if hazard.min() < alpha < hazard.max():
        ax.contour(xs, ys, hazard, levels=[alpha], colors="0.30", linestyles="--",
                   linewidths=1.0)
    ax.add_patch(Circle(point, args.radius, facecolor="#ffbf00", alpha=0.25, edgecolor="#b08000",
                        linewidth=1.0, label="keep clear (R = %g m)" % args.radius))
    ax.plot(*point, marker="+", color="#805c00", markersize=10, zorder=5)
    for name, label, colour in RUNS:
        path = read_path(os.path.join(args.out, name, "executed.csv"))
        closest = float(np.min(np.hypot(path[:, 0] - point[0], path[:, 1] - point[1])))
        length = float(np.sum(np.hypot(np.diff(path[:, 0]), np.diff(path[:, 1]))))
        ax.plot(path[:, 0], path[:, 1], color=colour, linewidth=2.0,
                label="%s: min dist %.2f m, %.1f m long" % (label, closest, length))
    ax.plot(*run["start"][:2], "o", color="#2ca02c", markersize=8, label="start")
    ax.plot(*run["goal"][:2], "*", color="#ffbf00", markeredgecolor="k", markersize=13,
            label="goal")
    ax.set_xlim(run["bounds"]["min"][0], run["bounds"]["max"][0])
    ax.set_ylim(run["bounds"]["min"][1], run["bounds"]["max"][1])
    ax.set_aspect("equal")
    ax.set_xlabel("x, m")
    ax.set_ylabel("y, m")
    ax.set_title("%s: a user cost term keeps the path clear of (%g, %g)\n"
                 "grey: true hazard g (dashed: g = alpha = %g)"
                 % (run.get("scenario", "run"), point[0], point[1], alpha), fontsize=9)
    ax.legend(loc="upper left", fontsize=7.5, framealpha=0.9)
    fig.tight_layout()
    output = args.output or os.path.join(args.out, "comparison.png")
    fig.savefig(output, dpi=150, metadata={"Software": None})
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
