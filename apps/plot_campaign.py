#!/usr/bin/python3
"""Figures of one riskplan campaign directory (what `riskplan campaign CONFIG --out DIR` writes).

Usage:  /usr/bin/python3 apps/plot_campaign.py DIR [--out FIGDIR] [--prefix NAME] [--quiet]
                                                  [--format png|pdf|svg[,...]]

Needs Debian's python3-matplotlib and python3-numpy (hence /usr/bin/python3). Runs headless.
Exit status: 0 on success, 2 when DIR or a file in it is missing or malformed (the message
names the file), 3 when matplotlib/numpy cannot be imported.

INPUTS (docs/campaigns.md describes every column)
  DIR/campaign.json  "name", "alpha", "variants": [{"name", "planner", "setting"}, ...],
                     "oracle": name of the oracle variant or ""
  DIR/episodes.csv   one row per (episode, variant); used: episode, variant, error,
                     max_true_hazard, path_length_ratio (empty when undefined),
                     goal_reached
  DIR/steps.csv      one row per step; used: variant, replanned, num_samples,
                     planning_time_ms

OUTPUTS (in FIGDIR, default DIR/figures; file names prefixed with NAME_ when --prefix is given;
each in every format of --format, default png, shown as .png below)
  exposure.png                 max true hazard along the executed path per episode, one
                               box + strip per variant, the α line dashed
  path_length_ratio.png        path length / the oracle's in the same episode, per variant
                               (episodes where both reached the goal); only with an oracle
  planning_time_vs_samples.png planning time of the (re)plans against the number of GP
                               samples they were made with, per variant (log scale): median
                               and quartiles per bin of samples; every variant is in the
                               legend, one without timed replans (the oracle's single plan
                               on the truth, a variant that never replanned) marked so
  safety_vs_length.png         the trade-off, one point per variant: the share of episodes
                               with max g > α (95 % Wilson interval) against the median path
                               length / the oracle's, the goal share in the legend; only
                               with an oracle
Figures are deterministic apart from the timing data they show: no timestamps, no Software
or Creator tag in the files.
"""

import argparse
import csv
import json
import math
import os
import sys

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as error:  # pragma: no cover - depends on the interpreter
    sys.stderr.write(
        "plot_campaign.py: error: %s; run with Debian's /usr/bin/python3 "
        "(packages python3-matplotlib, python3-numpy)\n" % error)
    sys.exit(3)

PROG = "plot_campaign.py"
FIGURE_DPI = 110
ALPHA_COLOUR = "0.30"
PLANNER_COLOURS = {"igpmp2": "#1f77b4", "bitstar": "#2ca02c", "oracle": "#7f7f7f"}
VARIANT_PALETTE = ["#1f77b4", "#ff7f0e", "#9467bd", "#d62728", "#2ca02c", "#8c564b",
                   "#e377c2", "#17becf", "#bcbd22"]
FIGURE_FORMATS = ("png", "pdf", "svg")
JITTER_SEED = 7  # strip-plot jitter: fixed, so the figure only changes with the data


class CampaignError(Exception):
    """A missing or malformed input; the message starts with the file's path."""


def read_json(path):
    if not os.path.isfile(path):
        raise CampaignError("%s: missing file" % path)
    try:
        with open(path, "r", encoding="utf-8") as stream:
            data = json.load(stream)
    except (OSError, UnicodeDecodeError) as error:
        raise CampaignError("%s: cannot read: %s" % (path, error))
    except json.JSONDecodeError as error:
        raise CampaignError("%s:%d:%d: invalid JSON: %s" % (path, error.lineno, error.colno,
                                                            error.msg))
    if not isinstance(data, dict):
        raise CampaignError("%s: expected a JSON object at the top level" % path)
    for key in ("name", "alpha", "variants"):
        if key not in data:
            raise CampaignError("%s: missing key \"%s\"" % (path, key))
    if not isinstance(data["variants"], list) or not data["variants"]:
        raise CampaignError("%s: \"variants\" must be a non-empty list" % path)
    for entry in data["variants"]:
        if not isinstance(entry, dict) or not isinstance(entry.get("name"), str):
            raise CampaignError("%s: every variant needs a \"name\"" % path)
    if not isinstance(data["alpha"], (int, float)) or not math.isfinite(data["alpha"]):
        raise CampaignError("%s: \"alpha\" must be a finite number" % path)
    return data


def read_csv(path, columns):
    """Rows as dicts of strings; checks that the named columns exist."""
    if not os.path.isfile(path):
        raise CampaignError("%s: missing file" % path)
    try:
        with open(path, "r", encoding="utf-8", newline="") as stream:
            reader = csv.DictReader(stream)
            missing = [c for c in columns if c not in (reader.fieldnames or [])]
            if missing:
                raise CampaignError("%s: missing column(s) %s" % (path, ", ".join(missing)))
            return list(reader)
    except (OSError, UnicodeDecodeError, csv.Error) as error:
        raise CampaignError("%s: cannot read: %s" % (path, error))


def number(row, key, path, line):
    text = row.get(key, "")
    if text is None or text == "":
        return math.nan
    try:
        return float(text)
    except ValueError:
        raise CampaignError("%s:%d: column %s: not a number: %r" % (path, line, key, text))


class Campaign:
    def __init__(self, directory):
        if not os.path.isdir(directory):
            raise CampaignError("%s: not a directory" % directory)
        self.meta = read_json(os.path.join(directory, "campaign.json"))
        self.name = self.meta["name"]
        self.alpha = float(self.meta["alpha"])
        self.variants = [v["name"] for v in self.meta["variants"]]
        self.planner = {v["name"]: v.get("planner", "") for v in self.meta["variants"]}
        self.oracle = self.meta.get("oracle", "") or ""

        path = os.path.join(directory, "episodes.csv")
        rows = read_csv(path, ("episode", "variant", "error", "max_true_hazard",
                               "path_length_ratio", "goal_reached"))
        self.max_hazard = {v: [] for v in self.variants}
        self.ratio = {v: [] for v in self.variants}
        self.goals = {v: 0 for v in self.variants}
        for line, row in enumerate(rows, start=2):
            variant = row["variant"]
            if variant not in self.max_hazard or row["error"]:
                continue
            self.max_hazard[variant].append(number(row, "max_true_hazard", path, line))
            self.goals[variant] += 1 if row["goal_reached"] in ("1", "true") else 0
            ratio = number(row, "path_length_ratio", path, line)
            if math.isfinite(ratio):
                self.ratio[variant].append(ratio)

        path = os.path.join(directory, "steps.csv")
        rows = read_csv(path, ("variant", "replanned", "num_samples", "planning_time_ms"))
        self.timing = {v: ([], []) for v in self.variants}
        for line, row in enumerate(rows, start=2):
            variant = row["variant"]
            if variant not in self.timing or row["replanned"] != "1":
                continue
            samples, ms = self.timing[variant]
            samples.append(number(row, "num_samples", path, line))
            ms.append(number(row, "planning_time_ms", path, line))


def colour(campaign, index):
    return VARIANT_PALETTE[index % len(VARIANT_PALETTE)]


def figure_metadata(fmt):
    """No timestamps or software tags: the same data give the same bytes."""
    if fmt == "pdf":
        return {"Creator": None, "Producer": None, "CreationDate": None}
    if fmt == "svg":
        return {"Creator": None, "Date": None}
    return {"Software": None}


def save_figure(fig, stem, formats):
    """Writes stem.<fmt> for each format; returns the paths."""
    paths = []
    for fmt in formats:
        path = "%s.%s" % (stem, fmt)
        fig.savefig(path, format=fmt, dpi=FIGURE_DPI, metadata=figure_metadata(fmt))
        paths.append(path)
    return paths


def parse_formats(text):
    """"png,svg" -> ["png", "svg"]; ValueError for anything but png, pdf, svg."""
    formats = []
    for token in text.split(","):
        token = token.strip().lower()
        if token not in FIGURE_FORMATS:
            raise ValueError("'%s' is not one of %s" % (token, ", ".join(FIGURE_FORMATS)))
        if token not in formats:
            formats.append(token)
    return formats


def strip_box(ax, campaign, values_by_variant, variants):
    rng = np.random.default_rng(JITTER_SEED)
    data = [np.asarray(values_by_variant[v], dtype=float) for v in variants]
    positions = np.arange(1, len(variants) + 1)
    nonempty = [i for i, d in enumerate(data) if d.size]
    if nonempty:
        ax.boxplot([data[i] for i in nonempty], positions=positions[nonempty], widths=0.55,
                   showfliers=False, medianprops={"color": "black"},
                   boxprops={"color": "0.35"}, whiskerprops={"color": "0.35"},
                   capprops={"color": "0.35"})
    for i, d in enumerate(data):
        if not d.size:
            continue
        x = positions[i] + rng.uniform(-0.18, 0.18, size=d.size)
        ax.scatter(x, d, s=9, alpha=0.55, color=colour(campaign, campaign.variants.index(
            variants[i])), edgecolors="none", zorder=3)
    ax.set_xticks(positions)
    ax.set_xticklabels(variants, rotation=20, ha="right")
    ax.set_xlim(0.4, len(variants) + 0.6)
    ax.grid(axis="y", color="0.9")


def plot_exposure(campaign):
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    strip_box(ax, campaign, campaign.max_hazard, campaign.variants)
    ax.axhline(campaign.alpha, color=ALPHA_COLOUR, linestyle="--", linewidth=1.0,
               label="α = %g" % campaign.alpha)
    ax.set_ylabel("max true hazard g along the path")
    ax.set_title("%s: exposure per episode" % campaign.name, fontsize=10)
    ax.set_ylim(bottom=0.0)
    ax.legend(loc="upper right", fontsize=8, frameon=False)
    fig.tight_layout()
    return fig


def plot_ratio(campaign):
    variants = [v for v in campaign.variants if v != campaign.oracle]
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    strip_box(ax, campaign, campaign.ratio, variants)
    ax.axhline(1.0, color=ALPHA_COLOUR, linestyle="--", linewidth=1.0, label="oracle")
    ax.set_ylabel("path length / oracle's")
    ax.set_title("%s: path length relative to the oracle (both reached the goal)" %
                 campaign.name, fontsize=10)
    ax.legend(loc="upper right", fontsize=8, frameon=False)
    fig.tight_layout()
    return fig


def wilson(successes, trials, z=1.96):
    """95 % Wilson score interval of a proportion, as (low, high)."""
    if trials == 0:
        return 0.0, 1.0
    p = successes / trials
    denominator = 1.0 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denominator
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denominator
    return max(0.0, centre - half), min(1.0, centre + half)


def plot_tradeoff(campaign):
    """Safety against length: where each variant sits on the trade-off."""
    variants = [v for v in campaign.variants if v != campaign.oracle]
    fig, ax = plt.subplots(figsize=(6.4, 5.0))
    for v in variants:
        runs = len(campaign.max_hazard[v])
        if runs == 0 or not campaign.ratio[v]:
            continue
        above = sum(1 for g in campaign.max_hazard[v] if g > campaign.alpha)
        low, high = wilson(above, runs)
        x = float(np.median(campaign.ratio[v]))
        y = 100.0 * above / runs
        c = colour(campaign, campaign.variants.index(v))
        ax.errorbar([x], [y], yerr=[[y - 100.0 * low], [100.0 * high - y]], fmt="o", color=c,
                    capsize=3, markersize=6,
                    label="%s (goal %d %%)" % (v, round(100.0 * campaign.goals[v] / runs)))
    ax.set_xlabel("median path length / oracle's (episodes both reached the goal)")
    ax.set_ylabel("episodes with max g > α [%]")
    ax.set_ylim(bottom=-1.0)
    ax.set_title("%s: exposure against length (95 %% Wilson intervals)" % campaign.name,
                 fontsize=10)
    ax.grid(color="0.9")
    # Points of similar variants overlap: a legend below names them all.
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2, fontsize=7.5,
              frameon=False)
    fig.tight_layout()
    return fig


def timing_series(campaign, variant):
    """(GP samples, planning ms) of the variant's timed replans: finite, positive times."""
    samples, ms = (np.asarray(a, dtype=float) for a in campaign.timing[variant])
    keep = np.isfinite(samples) & np.isfinite(ms) & (ms > 0)
    return samples[keep], ms[keep]


def plot_timing(campaign):
    """Every variant is named in the legend: one without a timed replan (the oracle plans once
    on the truth; a variant whose runs all failed, or which never replanned) gets an entry
    saying so instead of vanishing from the figure."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    drawn = False
    for index, variant in enumerate(campaign.variants):
        c = colour(campaign, index)
        if variant == campaign.oracle:
            ax.plot([], [], color=c, linestyle=":", linewidth=1.6,
                    label="%s (plans once on the truth, not drawn)" % variant)
            continue
        samples, ms = timing_series(campaign, variant)
        if not samples.size:
            why = "no replans" if campaign.max_hazard[variant] else "no completed runs"
            ax.plot([], [], color=c, linestyle=":", linewidth=1.6,
                    label="%s (%s)" % (variant, why))
            continue
        drawn = True
        # Median and interquartile range per bin of GP size (equal-width bins over the
        # variant's range); sparse bins are left out.
        edges = np.linspace(samples.min(), samples.max() + 1,
                            min(15, int(np.unique(samples).size)) + 1)
        centres, low, median, high = [], [], [], []
        for lo, hi in zip(edges[:-1], edges[1:]):
            inside = (samples >= lo) & (samples < hi)
            if np.count_nonzero(inside) >= 3:
                q25, q50, q75 = np.percentile(ms[inside], [25, 50, 75])
                centres.append(0.5 * (lo + hi))
                low.append(q25)
                median.append(q50)
                high.append(q75)
        if centres:
            ax.fill_between(centres, low, high, color=c, alpha=0.15, linewidth=0)
            # Markers where there are few bins: one bin alone is a line of no length, and
            # the variant would look absent.
            ax.plot(centres, median, color=c, linewidth=1.6, label=variant,
                    marker="o" if len(centres) < 4 else None, markersize=4)
        else:
            ax.scatter(samples, ms, s=8, color=c, label=variant)
    if drawn:
        ax.set_yscale("log")
    else:
        ax.text(0.5, 0.5, "no replanning steps", ha="center", va="center",
                transform=ax.transAxes)
    # Below the axes, so that no entry hides a curve.
    ax.legend(fontsize=7, frameon=False, ncol=3, loc="upper center",
              bbox_to_anchor=(0.5, -0.16))
    ax.set_xlabel("GP samples at planning time")
    ax.set_ylabel("planning time (ms, wall clock)")
    ax.set_title("%s: planning time against GP size (median, quartiles)" % campaign.name,
                 fontsize=10)
    ax.grid(color="0.92")
    fig.tight_layout()
    return fig


def parse_args(argv):
    parser = argparse.ArgumentParser(
        prog=PROG, description="Figures of a riskplan campaign directory.")
    parser.add_argument("directory", help="campaign output directory")
    parser.add_argument("--out", help="directory for the figures (default DIR/figures)")
    parser.add_argument("--prefix", default="", help="prefix of the figure file names")
    parser.add_argument("--quiet", action="store_true", help="print nothing on success")
    parser.add_argument("--format", default="png", metavar="FMT[,FMT]",
                        help="figure file format(s): png, pdf, svg, comma-separated "
                        "(default png)")
    args = parser.parse_args(argv)
    try:
        args.formats = parse_formats(args.format)
    except ValueError as error:
        parser.error("--format: %s" % error)
    return args


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    say = (lambda message: None) if args.quiet else (lambda message: print(message, flush=True))
    try:
        campaign = Campaign(args.directory)
    except CampaignError as error:
        sys.stderr.write("%s: error: %s\n" % (PROG, error))
        return 2
    out = args.out or os.path.join(args.directory, "figures")
    os.makedirs(out, exist_ok=True)
    prefix = args.prefix + "_" if args.prefix else ""
    jobs = [("exposure", plot_exposure)]
    if campaign.oracle:
        jobs.append(("path_length_ratio", plot_ratio))
    jobs.append(("planning_time_vs_samples", plot_timing))
    if campaign.oracle:
        jobs.append(("safety_vs_length", plot_tradeoff))
    for name, plot in jobs:
        fig = plot(campaign)
        paths = save_figure(fig, os.path.join(out, prefix + name), args.formats)
        plt.close(fig)
        say("%s: %s" % (PROG, ", ".join(paths)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
