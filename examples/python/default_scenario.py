#!/usr/bin/python3
"""The default scenario (the one scripts/run_default.sh replays: the paper's experiment 2, a car,
a central obstacle, one hidden hazard source, risk-aware iGPMP2) from Python: runs its episode,
prints its metrics — the same text `riskplan replay` writes to metrics.json for this scenario
and seed — and draws its own figure with matplotlib.

Usage (from the repository root, after the README's build):
  PYTHONPATH=build/python /usr/bin/python3 examples/python/default_scenario.py \
      --out out/python/default_scenario.png
Options: [SCENARIO] (default: the shipped experiment2_car.yaml) [--seed N] [--out PNG]
Exit status: 0 mission accomplished, 1 mission failed, 2 bad input (the ScenarioError's
file:line:col: key: message on stderr).
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import riskplan  # noqa: E402


def belief_risk(scenario, episode, xs, ys):
    """r_β of the belief after the last step: the scenario's GP prior conditioned on the
    episode's samples (its hyperparameters are fixed when gp.fit_period is 0)."""
    gp = scenario.make_gp()
    samples = episode.samples
    gp.add_samples(samples[:, :2], samples[:, 2])
    grid = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    return scenario.make_risk_cost(gp).risk(grid).reshape(len(ys), len(xs))


def draw(scenario, episode, out_png):
    world = scenario.world()
    lo, hi = world.bounds_min, world.bounds_max
    xs = np.linspace(lo[0], hi[0], 161)
    ys = np.linspace(lo[1], hi[1], 161)
    grid = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    truth = scenario.hazard()(grid).reshape(len(ys), len(xs))
    risk = belief_risk(scenario, episode, xs, ys)
    alpha = scenario.alpha
    m = episode.metrics

    fig, (ax_map, ax_g) = plt.subplots(1, 2, figsize=(12, 5.2), gridspec_kw={"width_ratios": [1.1, 1]})
    filled = ax_map.contourf(xs, ys, risk, levels=20, cmap="viridis")
    fig.colorbar(filled, ax=ax_map, label="belief r_β after the last step")
    ax_map.contour(xs, ys, risk, levels=[alpha], colors="magenta", linewidths=1.2)
    ax_map.contour(xs, ys, truth, levels=6, colors="0.6", linewidths=0.8)
    ax_map.contour(xs, ys, truth, levels=[alpha], colors="0.3", linestyles="--", linewidths=1.0)
    occupancy = np.ma.masked_where(~world.occupancy, np.ones(world.occupancy.shape))
    r = world.resolution
    ox, oy = world.origin
    ax_map.imshow(occupancy, origin="lower", cmap="gray", vmin=0, vmax=2, interpolation="nearest", zorder=3,
                  extent=(ox, ox + r * occupancy.shape[1], oy, oy + r * occupancy.shape[0]))
    first_plan = episode.plans[0][1]
    ax_map.plot(first_plan[:, 1], first_plan[:, 2], "r--", lw=1.2, label="first plan")
    ax_map.plot(episode.path[:, 0], episode.path[:, 1], "k-", lw=2, label="executed path")
    ax_map.plot(episode.samples[:, 0], episode.samples[:, 1], ".", color="white", ms=2.5)
    ax_map.plot(*scenario.start, "go", ms=8, label="start")
    ax_map.plot(*scenario.goal, "b*", ms=12, label="goal")
    ax_map.set_xlim(lo[0], hi[0])
    ax_map.set_ylim(lo[1], hi[1])
    ax_map.set_aspect("equal")
    ax_map.set_title(f"{scenario.name}: {scenario.planner}, {scenario.robot_type} robot")
    ax_map.legend(loc="upper left", fontsize=8)

    path = episode.path
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    ax_g.plot(arc, scenario.hazard()(path), "k-", label="true hazard g along the path")
    ax_g.axhline(alpha, color="r", ls="--", label=f"α = {alpha:g}")
    ax_g.set_xlabel("arc length (m)")
    ax_g.set_ylabel("g")
    ax_g.set_title(f"{m['verdict']}: max g {m['max_true_hazard']:.3g}, path {m['path_length_m']:.2f} m")
    ax_g.legend()
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(out_png)), exist_ok=True)
    fig.savefig(out_png, dpi=110)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?",
                        default=os.path.join(riskplan.DATA_DIR, "scenarios", "experiment2_car.yaml"))
    parser.add_argument("--seed", type=int, help="override the scenario's seed")
    parser.add_argument("--out", default="out/python/default_scenario.png", help="PNG to write")
    args = parser.parse_args()
    try:
        scenario = riskplan.load_scenario(args.scenario)
    except riskplan.ScenarioError as error:
        print(error, file=sys.stderr)
        return 2
    if args.seed is not None:
        scenario.seed = args.seed
    episode = riskplan.run_episode(scenario)
    print(episode.metrics_json)
    draw(scenario, episode, args.out)
    print(f"figure: {args.out}", file=sys.stderr)
    m = episode.metrics
    ok = m["goal_reached"] and m["collision_free"] and m["max_true_hazard"] <= scenario.alpha
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
