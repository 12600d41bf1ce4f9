#!/usr/bin/python3
"""Writes a synthetic riskplan run directory (the contract in docs/run_directory.md) so
the plotter can be tested without the C++ side.

Usage: /usr/bin/python3 tests/apps/plot_fixture.py DIR [--steps N] [--robot point|car]
                                                  [--planner bitstar|igpmp2]

The world is 10 m × 10 m with two hazard sources (docs/math.md#hazard-model form, k = 100) and a
circular obstacle of radius 1 m. The robot follows a fixed curved path from the bottom-left
to the top-right corner, samples g + noise at each step, and the belief is the CVaR of an
actual squared-exponential GP posterior fitted to those samples, so the figures look like a
real run; its mean and σ grids are written beside it (fields/mean_step_NNNN.csv,
sigma_step_NNNN.csv). BIT* runs replan at step 0 and at two event triggers (steps ⌊N/4⌋ and
⌊N/2⌋+2), which steps.csv counts (triggered, trigger_count); iGPMP2 runs replan every step and
have no triggers. make_campaign writes a campaign directory for plot_campaign.py. Fixed seed:
the output is reproducible.
"""

import argparse
import json
import math
import os
import sys

import numpy as np

ALPHA = 30.0
BETA = 0.05
CVAR_FACTOR = 2.0627  # φ(z_β)/β for β = 0.05 (docs/math.md#risk-metrics)
NOISE_VARIANCE = 0.5
SIGNAL_STD = 20.0
LENGTH_SCALE = 1.3
OBSTACLE_CENTRE = (5.3, 5.0)
OBSTACLE_RADIUS = 1.0
SOURCES = ((2.6, 6.8), (7.2, 3.0))  # hazard peaks, m
WAYPOINTS = np.array([[0.8, 0.8], [2.6, 2.4], [4.2, 3.4], [3.8, 5.3], [3.6, 6.3], [5.2, 7.2],
                      [7.0, 8.0], [9.2, 9.2]])
ROBOT_RADIUS = 0.2
SUBSTEPS = 6  # executed rows per step


def hazard(x, y):
    total = np.zeros_like(np.asarray(x, dtype=float))
    for cx, cy in SOURCES:
        total = total + 100.0 * np.exp(-((x - cx) / 1.1) ** 2) * np.exp(-((y - cy) / 0.9) ** 2)
    return total


def sdf(x, y):
    return np.hypot(x - OBSTACLE_CENTRE[0], y - OBSTACLE_CENTRE[1]) - OBSTACLE_RADIUS


def catmull_rom(points, samples_per_segment=60):
    padded = np.vstack([2 * points[0] - points[1], points, 2 * points[-1] - points[-2]])
    out = []
    for i in range(1, len(padded) - 2):
        p0, p1, p2, p3 = padded[i - 1], padded[i], padded[i + 1], padded[i + 2]
        for u in np.linspace(0.0, 1.0, samples_per_segment, endpoint=False):
            out.append(0.5 * ((2 * p1) + (-p0 + p2) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u**2 +
                              (-p0 + 3 * p1 - 3 * p2 + p3) * u**3))
    out.append(points[-1])
    return np.array(out)


def resample(curve, count):
    """count points equally spaced in arc length along a polyline."""
    seg = np.hypot(*np.diff(curve, axis=0).T)
    s = np.concatenate(([0.0], np.cumsum(seg)))
    targets = np.linspace(0.0, s[-1], count)
    return np.column_stack([np.interp(targets, s, curve[:, 0]), np.interp(targets, s, curve[:, 1])])


def headings(points):
    d = np.gradient(points, axis=0)
    return np.arctan2(d[:, 1], d[:, 0])


class Gp:
    def __init__(self):
        self.x = np.zeros((0, 2))
        self.z = np.zeros(0)

    def add(self, point, value):
        self.x = np.vstack([self.x, point])
        self.z = np.append(self.z, value)

    def kernel(self, a, b):
        d2 = ((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=2)
        return SIGNAL_STD**2 * np.exp(-d2 / (2 * LENGTH_SCALE**2))

    def posterior(self, points):
        """(μ, σ) of the latent hazard at the points."""
        K = self.kernel(self.x, self.x) + NOISE_VARIANCE * np.eye(len(self.z))
        L = np.linalg.cholesky(K)
        k = self.kernel(points, self.x)
        alpha = np.linalg.solve(L.T, np.linalg.solve(L, self.z))
        mean = k @ alpha
        v = np.linalg.solve(L, k.T)
        var = np.maximum(SIGNAL_STD**2 - (v**2).sum(axis=0), 1e-12)
        return mean, np.sqrt(var)

    def cvar(self, points):
        mean, sigma = self.posterior(points)
        return mean + CVAR_FACTOR * sigma


def write_field(path, values):
    with open(path, "w") as stream:
        for row in values:
            stream.write(",".join("%.6g" % v for v in row) + "\n")


def write_csv(path, header, rows):
    with open(path, "w") as stream:
        stream.write(header + "\n")
        for row in rows:
            stream.write(",".join(("%d" % v) if isinstance(v, (int, np.integer)) else
                                  ("%.6g" % v) for v in row) + "\n")


def make_run(directory, steps=30, robot="point", planner="bitstar", seed=7, gp_fields=True,
             trigger_columns=True):
    """Writes the run directory; returns a dict of what a plotter run must produce.
    gp_fields: also the GP's mean and σ grids per step; trigger_columns: steps.csv has
    triggered and trigger_count (both as riskplan writes them; off, as older runs)."""
    rng = np.random.default_rng(seed)
    os.makedirs(os.path.join(directory, "fields"), exist_ok=True)
    os.makedirs(os.path.join(directory, "plans"), exist_ok=True)

    dx, nx, ny = 0.1, 100, 100
    grid = {"x0": 0.05, "y0": 0.05, "dx": dx, "nx": nx, "ny": ny}
    xs = grid["x0"] + dx * np.arange(nx)
    ys = grid["y0"] + dx * np.arange(ny)
    X, Y = np.meshgrid(xs, ys)
    with open(os.path.join(directory, "fields", "grid.json"), "w") as stream:
        json.dump(grid, stream, indent=2)
    write_field(os.path.join(directory, "fields", "true_hazard.csv"), hazard(X, Y))
    write_field(os.path.join(directory, "fields", "sdf.csv"), sdf(X, Y))

    # Executed path: steps + 1 positions along the curve, SUBSTEPS rows between them.
    dense = resample(catmull_rom(WAYPOINTS), steps * SUBSTEPS + 1)
    assert np.all(sdf(dense[:, 0], dense[:, 1]) > ROBOT_RADIUS), "fixture path hits obstacle"
    theta = headings(dense)
    positions = dense[::SUBSTEPS]
    dt = 1.0
    executed = []
    for i, (x, y) in enumerate(dense):
        step = int(math.ceil(i / SUBSTEPS))
        executed.append((step, i * dt / SUBSTEPS, x, y, theta[i] if robot == "car" else 0.0,
                         float(hazard(x, y))))
    write_csv(os.path.join(directory, "executed.csv"), "step,t,x,y,theta,true_hazard", executed)

    if planner == "bitstar":
        triggers = [steps // 4, steps // 2 + 2]
        replan_steps = [0] + triggers
    else:
        triggers = []
        replan_steps = list(range(steps + 1))

    gp = Gp()
    grid_points = np.column_stack([X.ravel(), Y.ravel()])
    samples, step_rows = [], []
    current_plan = None
    for step in range(steps + 1):
        px, py = positions[step]
        z = float(hazard(px, py) + rng.normal(0.0, math.sqrt(NOISE_VARIANCE)))
        gp.add(positions[step], z)
        samples.append((step, px, py, z))
        mean, sigma = gp.posterior(grid_points)
        belief = (mean + CVAR_FACTOR * sigma).reshape(ny, nx)
        write_field(os.path.join(directory, "fields", "belief_step_%04d.csv" % step), belief)
        if gp_fields:
            write_field(os.path.join(directory, "fields", "mean_step_%04d.csv" % step),
                        mean.reshape(ny, nx))
            write_field(os.path.join(directory, "fields", "sigma_step_%04d.csv" % step),
                        sigma.reshape(ny, nx))
        replanned = step in replan_steps
        if replanned:
            # The plan: the rest of the true path, pushed sideways by an amount that shrinks
            # as the run goes on (the planner "learns" the hazard).
            rest = dense[step * SUBSTEPS:]
            if len(rest) < 2:
                rest = np.vstack([rest, rest])
            u = np.linspace(0.0, 1.0, len(rest))
            chord = rest[-1] - rest[0]
            normal = np.array([-chord[1], chord[0]]) / max(np.hypot(*chord), 1e-9)
            push = 1.4 * math.exp(-step / 6.0) * np.sin(np.pi * u)
            plan = rest + push[:, None] * normal[None, :]
            plan_theta = headings(plan) if robot == "car" else np.zeros(len(plan))
            write_csv(os.path.join(directory, "plans", "plan_step_%04d.csv" % step), "x,y,theta",
                      [(a, b, c) for (a, b), c in zip(plan, plan_theta)])
            current_plan = plan
        plan_risk = float(gp.cvar(current_plan).max())
        planning_ms = (3000.0 if planner == "bitstar" else 40.0 + 10.0 * rng.random()) \
            if replanned else 1.0 + rng.random()
        trigger_count = sum(1 for s in triggers if s <= step)
        step_rows.append((step, step * dt, planning_ms, plan_risk, step + 1, int(replanned),
                          int(step in triggers), trigger_count))
    write_csv(os.path.join(directory, "samples.csv"), "step,x,y,z", samples)
    write_csv(os.path.join(directory, "triggers.csv"), "step,x,y",
              [(s, positions[s][0], positions[s][1]) for s in triggers])
    if trigger_columns:
        write_csv(os.path.join(directory, "steps.csv"), "step,t,planning_time_ms,max_plan_risk,"
                  "num_samples,replanned,triggered,trigger_count", step_rows)
    else:  # a run directory from before steps.csv counted triggers: triggers.csv says it
        write_csv(os.path.join(directory, "steps.csv"),
                  "step,t,planning_time_ms,max_plan_risk,num_samples,replanned",
                  [row[:6] for row in step_rows])

    snapshots = sorted({0, steps // 3, (2 * steps) // 3})
    run = {
        "scenario": "fixture_two_sources",
        "planner": planner,
        "robot": robot,
        "alpha": ALPHA,
        "risk_metric": "cvar",
        "beta": BETA,
        "bounds": {"min": [0.0, 0.0], "max": [10.0, 10.0]},
        "robot_radius": ROBOT_RADIUS,
        "start": [float(positions[0][0]), float(positions[0][1])],
        "goal": [float(positions[-1][0]), float(positions[-1][1])],
        "snapshot_steps": snapshots,
        "animation": True,
    }
    with open(os.path.join(directory, "run.json"), "w") as stream:
        json.dump(run, stream, indent=2)
    g_path = np.array([row[5] for row in executed])
    metrics = {
        "reached_goal": True,
        "path_length_m": float(np.hypot(*np.diff(dense, axis=0).T).sum()),
        "max_true_hazard": float(g_path.max()),
        "time_above_alpha_s": float(np.count_nonzero(g_path > ALPHA) * dt / SUBSTEPS),
        "replans": len(replan_steps),
        "planning": {"total_ms": float(sum(r[2] for r in step_rows)),
                     "median_ms": float(np.median([r[2] for r in step_rows]))},
    }
    with open(os.path.join(directory, "metrics.json"), "w") as stream:
        json.dump(metrics, stream, indent=2)
    return {"steps": steps, "snapshots": snapshots, "triggers": triggers,
            "times": [row[1] for row in step_rows]}


def make_campaign(directory, seed=3):
    """A campaign directory (docs/campaigns.md) for plot_campaign.py: five variants, of which
    "never" has no replanning step (its runs kept their first plan), "broken" only failed
    runs (error column set, no steps) and "short" replans only at one GP size (one bin of
    the timing figure), plus the oracle. Returns the variant names."""
    rng = np.random.default_rng(seed)
    os.makedirs(directory, exist_ok=True)
    variants = [("cvar", "igpmp2"), ("bitstar", "bitstar"), ("never", "igpmp2"),
                ("broken", "igpmp2"), ("short", "igpmp2"), ("oracle", "oracle")]
    meta = {"name": "fixture_campaign", "alpha": ALPHA, "oracle": "oracle",
            "variants": [{"name": n, "planner": p, "setting": ""} for n, p in variants]}
    with open(os.path.join(directory, "campaign.json"), "w") as stream:
        json.dump(meta, stream, indent=2)
    episodes, steps = [], []
    for episode in range(6):
        for name, planner in variants:
            error = "could not run" if name == "broken" else ""
            hazard_max = "" if error else "%.4g" % (20.0 + 15.0 * rng.random())
            ratio = "" if error or name == "oracle" else "%.4g" % (1.0 + 0.3 * rng.random())
            episodes.append((episode, name, error, hazard_max, ratio, "0" if error else "1"))
            if error:
                continue
            for step in range(25):
                replanned = {"cvar": True, "bitstar": step % 6 == 0, "never": step == 0,
                             "short": step < 4, "oracle": step == 0}[name]
                samples = 1 if name == "short" else step + 1
                if name == "never" and step == 0:
                    ms = ""  # not timed: a plan kept from the start
                elif replanned:
                    ms = "%.4g" % ({"bitstar": 3000.0, "oracle": 50.0}.get(name, 10.0) *
                                   (1.0 + rng.random()))
                else:
                    ms = "%.4g" % (0.1 * rng.random())
                steps.append((episode, name, step, samples, "1" if replanned else "0", ms))
    with open(os.path.join(directory, "episodes.csv"), "w") as stream:
        stream.write("episode,variant,error,max_true_hazard,path_length_ratio,goal_reached\n")
        for row in episodes:
            stream.write(",".join(str(v) for v in row) + "\n")
    with open(os.path.join(directory, "steps.csv"), "w") as stream:
        stream.write("episode,variant,step,num_samples,replanned,planning_time_ms\n")
        for row in steps:
            stream.write(",".join(str(v) for v in row) + "\n")
    return [name for name, _ in variants]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory")
    parser.add_argument("--steps", type=int, default=30)
    parser.add_argument("--robot", choices=("point", "car"), default="point")
    parser.add_argument("--planner", choices=("bitstar", "igpmp2"), default="bitstar")
    args = parser.parse_args(argv)
    if args.steps < 4:
        parser.error("--steps must be >= 4")
    make_run(args.directory, args.steps, args.robot, args.planner)
    return 0


if __name__ == "__main__":
    sys.exit(main())
