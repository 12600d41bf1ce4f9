#!/usr/bin/python3
"""Sweeps the hazard threshold α on a shipped scenario and plots exposure (the maximum true
hazard along the executed path) against path length: a higher α lets the robot take a
shorter, more exposed path. Prints the table; a risk-unaware run is the reference point.

Usage (from the repository root, after the README's build):
  PYTHONPATH=build/python /usr/bin/python3 examples/python/alpha_sweep.py \
      --out out/python/alpha_sweep.png
Options: [SCENARIO] (default: the shipped source_on_line.yaml, ~5 s a run)
         [--alphas 30,45,60,80] [--no-unaware] [--out PNG]
Every α must keep the GP prior's risk of unexplored space below it (`riskplan validate
--explain SCENARIO` prints it); α_plan is derived from each α.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import riskplan  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?",
                        default=os.path.join(riskplan.DATA_DIR, "scenarios", "source_on_line.yaml"))
    parser.add_argument("--alphas", default="30,45,60,80", help="comma-separated α values")
    parser.add_argument("--no-unaware", action="store_true", help="skip the risk-unaware run")
    parser.add_argument("--out", default="out/python/alpha_sweep.png", help="PNG to write")
    args = parser.parse_args()
    try:
        alphas = [float(a) for a in args.alphas.split(",") if a.strip()]
    except ValueError:
        print(f"alpha_sweep: --alphas must be numbers separated by commas, not '{args.alphas}'",
              file=sys.stderr)
        return 2
    if not alphas:
        print("alpha_sweep: --alphas is empty", file=sys.stderr)
        return 2
    try:
        base = riskplan.load_scenario(args.scenario)
        runs = []
        for alpha in alphas:
            scenario = base.copy()
            scenario.alpha = alpha
            scenario.alpha_plan = None  # derived from this α
            scenario.check()
            runs.append((f"{alpha:g}", alpha, riskplan.run_episode(scenario)))
        if not args.no_unaware:
            runs.append(("off", None, riskplan.run_episode(base, risk=False)))
    except riskplan.ScenarioError as error:
        print(error, file=sys.stderr)
        return 2

    print(f"{base.name}: exposure (max true hazard along the executed path) vs path length")
    print(f"{'alpha':>7} {'max g':>9} {'path m':>8} {'goal':>5} {'verdict':>11} {'within alpha':>13}")
    for label, alpha, episode in runs:
        m = episode.metrics
        exposure = float(base.hazard()(episode.path).max())  # = m["max_true_hazard"]
        within = "-" if alpha is None else ("yes" if exposure <= alpha else "NO")
        print(f"{label:>7} {exposure:9.2f} {m['path_length_m']:8.2f} "
              f"{'yes' if m['goal_reached'] else 'no':>5} {m['verdict']:>11} {within:>13}")

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    for label, alpha, episode in runs:
        m = episode.metrics
        marker, colour = ("x", "red") if alpha is None else ("o", "black")
        ax.plot(m["path_length_m"], m["max_true_hazard"], marker, color=colour, ms=8)
        ax.annotate("risk off" if alpha is None else f"α = {label}",
                    (m["path_length_m"], m["max_true_hazard"]), textcoords="offset points",
                    xytext=(6, 4))
    aware = [(e.metrics["path_length_m"], e.metrics["max_true_hazard"]) for _, a, e in runs if a is not None]
    ax.plot([p for p, _ in aware], [g for _, g in aware], "k-", lw=0.8, alpha=0.5)
    ax.set_xlabel("executed path length (m)")
    ax.set_ylabel("exposure: max true hazard along the path")
    ax.set_title(f"{base.name}: α sweep ({base.metric}, β = {base.beta:g})")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"figure: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
