#!/usr/bin/python3
"""Figures and animation for one riskplan run directory (the paper's Fig. 1 / Fig. 2 style).

Usage:  /usr/bin/python3 apps/plot_run.py DIR [--no-animation] [--quiet] [--max-frames N]

Needs Debian's python3-matplotlib and python3-numpy (hence /usr/bin/python3). Runs headless.
Exit status: 0 on success, 2 when DIR or a file in it is missing or malformed (the message
names the file), 3 when matplotlib/numpy cannot be imported.

The run directory it reads is specified in docs/run_directory.md ("The plotting contract"):
the files, columns and conventions checked below, written by sim/src/run_output.cpp.

OUTPUTS
  DIR/figures/initial.png        first step: initial belief and initial plan
  DIR/figures/step_NNNN.png      one per snapshot step
  DIR/figures/final.png          last step: whole traversed path, final belief, no plan
  DIR/figures/summary.png        g along the executed path vs arc length (with α), max plan
                                 risk per step (with α), planning time per step, metrics
  DIR/animation.gif              one frame per step (every k-th step when there are more
                                 than --max-frames, default 150; the last step always)
Figures are deterministic: no timestamps, no Software tag in the PNGs.

Drawing convention (one for both planners; the paper swaps them between its two figures):
the current plan is red, the traversed path black. True hazard g: grey level-set lines,
dashed darker grey at g = α. Belief: filled coloured level sets with a colour bar, magenta
line at r_β = α. Obstacles filled dark. GP samples: small white dots. Triggers: red stars.
"""

import argparse
import csv
import json
import math
import os
import re
import sys
import warnings

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import animation as mpl_animation
    from matplotlib.colors import LinearSegmentedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Patch
    from matplotlib.ticker import LogLocator, MaxNLocator
    from PIL import Image
except ImportError as error:  # pragma: no cover - depends on the interpreter
    sys.stderr.write(
        "plot_run.py: error: %s; run with Debian's /usr/bin/python3 "
        "(packages python3-matplotlib, python3-numpy)\n" % error)
    sys.exit(3)

PROG = "plot_run.py"
DEFAULT_MAX_FRAMES = 150
FRAME_DPI = 80
FIGURE_DPI = 150
FRAME_MS = 200
FINAL_HOLD_FRAMES = 5  # the last frame is repeated so a looping GIF pauses on the result

PLAN_COLOUR = "#d62728"
PATH_COLOUR = "black"
BELIEF_ALPHA_COLOUR = "#e020e0"
TRUE_ALPHA_COLOUR = "0.30"
OBSTACLE_COLOUR = "0.18"
START_COLOUR = "#2ca02c"
GOAL_COLOUR = "#ffbf00"

PLANNER_LABELS = {"igpmp2": "iGPMP2", "bitstar": "BIT*", "cautious": "cautious iGPMP2"}
STEP_FILE_RE = re.compile(r"^(?:belief|plan)_step_(\d+)\.csv$")

RUN_COLUMNS = {
    "executed.csv": ("step", "t", "x", "y", "theta", "true_hazard"),
    "samples.csv": ("step", "x", "y", "z"),
    "triggers.csv": ("step", "x", "y"),
    "steps.csv": ("step", "t", "planning_time_ms", "max_plan_risk", "num_samples",
                  "replanned"),
    "plan": ("x", "y", "theta"),
}


_FAST_OCTREE = getattr(getattr(Image, "Quantize", Image), "FASTOCTREE", 2)


class CompactPillowWriter(mpl_animation.PillowWriter):
    """PillowWriter that keeps each frame as an 8-bit palette image instead of RGBA: a quarter
    of the memory for long runs, same GIF (GIF is 8-bit anyway)."""

    def grab_frame(self, **savefig_kwargs):
        super().grab_frame(**savefig_kwargs)
        # The conversion Pillow's GIF encoder makes of an RGBA frame at save time anyway
        # (fast octree; median cut gives ~40 % larger files on these figures).
        self._frames[-1] = self._frames[-1].quantize(colors=256, method=_FAST_OCTREE)


class RunError(Exception):
    """A missing or malformed input; the message starts with the file's path."""


# ----------------------------------------------------------------------------------------
# Loading and validation
# ----------------------------------------------------------------------------------------


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(
        value)


def read_json(path):
    if not os.path.isfile(path):
        raise RunError("%s: missing file" % path)
    try:
        with open(path, "r", encoding="utf-8") as stream:
            data = json.load(stream)
    except (OSError, UnicodeDecodeError) as error:
        raise RunError("%s: cannot read: %s" % (path, error))
    except json.JSONDecodeError as error:
        raise RunError("%s:%d:%d: invalid JSON: %s" % (path, error.lineno, error.colno, error.msg))
    if not isinstance(data, dict):
        raise RunError("%s: expected a JSON object at the top level" % path)
    return data


def _need(data, key, path, check, what):
    if key not in data:
        raise RunError("%s: missing key \"%s\"" % (path, key))
    value = data[key]
    if not check(value):
        raise RunError("%s: key \"%s\" must be %s, got %s" % (path, key, what, json.dumps(value)))
    return value


def _is_point(value):
    return isinstance(value, list) and len(value) in (2, 3) and all(_is_number(v) for v in value)


def _is_int(value):
    return isinstance(value, int) and not isinstance(value, bool)


def load_run_json(path):
    data = read_json(path)
    run = {
        "scenario": _need(data, "scenario", path, lambda v: isinstance(v, str), "a string"),
        "planner": _need(data, "planner", path, lambda v: isinstance(v, str), "a string"),
        "robot": _need(data, "robot", path, lambda v: isinstance(v, str), "a string"),
        "alpha": float(_need(data, "alpha", path, _is_number, "a number")),
        "risk_metric": _need(data, "risk_metric", path, lambda v: isinstance(v, str),
                             "a string"),
        "beta": float(_need(data, "beta", path, lambda v: _is_number(v) and 0.0 < v < 1.0,
                            "a number in (0, 1)")),
        "robot_radius": float(_need(data, "robot_radius", path,
                                    lambda v: _is_number(v) and v >= 0.0, "a number >= 0")),
        "start": _need(data, "start", path, _is_point, "[x, y] or [x, y, theta]"),
        "goal": _need(data, "goal", path, _is_point, "[x, y] or [x, y, theta]"),
        "snapshot_steps": _need(
            data, "snapshot_steps", path,
            lambda v: isinstance(v, list) and all(_is_int(s) for s in v), "a list of integers"),
        "animation": _need(data, "animation", path, lambda v: isinstance(v, bool),
                           "true or false"),
    }
    bounds = _need(
        data, "bounds", path,
        lambda v: isinstance(v, dict) and _is_point(v.get("min")) and _is_point(v.get("max"))
        and len(v["min"]) == 2 and len(v["max"]) == 2,
        "{\"min\": [x, y], \"max\": [x, y]}")
    run["bounds_min"] = np.array(bounds["min"], dtype=float)
    run["bounds_max"] = np.array(bounds["max"], dtype=float)
    if not np.all(run["bounds_max"] > run["bounds_min"]):
        raise RunError("%s: key \"bounds\": max %s must exceed min %s in both axes" %
                       (path, bounds["max"], bounds["min"]))
    return run


def load_grid_json(path):
    data = read_json(path)
    grid = {
        "x0": float(_need(data, "x0", path, _is_number, "a number")),
        "y0": float(_need(data, "y0", path, _is_number, "a number")),
        "dx": float(_need(data, "dx", path, lambda v: _is_number(v) and v > 0, "a number > 0")),
        "nx": _need(data, "nx", path, lambda v: _is_int(v) and v >= 2, "an integer >= 2"),
        "ny": _need(data, "ny", path, lambda v: _is_int(v) and v >= 2, "an integer >= 2"),
    }
    return grid


def read_field(path, grid):
    """ny × nx array; row j is y = y0 + j·dx."""
    if not os.path.isfile(path):
        raise RunError("%s: missing file" % path)
    rows = []
    try:
        with open(path, "r", encoding="utf-8") as stream:
            for line_number, line in enumerate(stream, start=1):
                line = line.strip()
                if not line:
                    continue
                try:
                    values = [float(item) for item in line.split(",")]
                except ValueError:
                    raise RunError("%s:%d: not a comma-separated list of numbers" %
                                   (path, line_number))
                if len(values) != grid["nx"]:
                    raise RunError("%s:%d: %d values, grid.json says nx = %d" %
                                   (path, line_number, len(values), grid["nx"]))
                if not all(math.isfinite(v) for v in values):
                    raise RunError("%s:%d: non-finite value" % (path, line_number))
                rows.append(values)
    except (OSError, UnicodeDecodeError) as error:
        raise RunError("%s: cannot read: %s" % (path, error))
    if len(rows) != grid["ny"]:
        raise RunError("%s: %d rows, grid.json says ny = %d" % (path, len(rows), grid["ny"]))
    return np.array(rows, dtype=float)


def read_table(path, columns, int_columns=(), required=True):
    """Dict column -> 1-D array. Missing optional file -> empty arrays."""
    if not os.path.isfile(path):
        if required:
            raise RunError("%s: missing file" % path)
        return {name: np.zeros(0, dtype=int if name in int_columns else float)
                for name in columns}
    try:
        with open(path, "r", encoding="utf-8", newline="") as stream:
            reader = csv.reader(stream)
            header = None
            for header_row in reader:
                if any(cell.strip() for cell in header_row):
                    header = [cell.strip() for cell in header_row]
                    break
            if header is None:
                raise RunError("%s: empty file, expected header %s" % (path, ",".join(columns)))
            missing = [name for name in columns if name not in header]
            if missing:
                raise RunError("%s:1: header lacks column(s) %s (expected %s)" %
                               (path, ",".join(missing), ",".join(columns)))
            index = {name: header.index(name) for name in columns}
            data = {name: [] for name in columns}
            for row in reader:
                if not any(cell.strip() for cell in row):
                    continue
                line_number = reader.line_num
                if len(row) != len(header):
                    raise RunError("%s:%d: %d fields, header has %d" %
                                   (path, line_number, len(row), len(header)))
                for name in columns:
                    cell = row[index[name]].strip()
                    try:
                        value = float(cell)
                    except ValueError:
                        raise RunError("%s:%d: column %s: \"%s\" is not a number" %
                                       (path, line_number, name, cell))
                    if not math.isfinite(value):
                        raise RunError("%s:%d: column %s: non-finite value" %
                                       (path, line_number, name))
                    if name in int_columns and value != int(value):
                        raise RunError("%s:%d: column %s: \"%s\" is not an integer" %
                                       (path, line_number, name, cell))
                    data[name].append(value)
    except (OSError, UnicodeDecodeError) as error:
        raise RunError("%s: cannot read: %s" % (path, error))
    return {name: np.array(values, dtype=int if name in int_columns else float)
            for name, values in data.items()}


def list_step_files(folder, prefix):
    """{step: path} for prefix_step_NNNN.csv in folder (missing folder -> empty)."""
    found = {}
    if not os.path.isdir(folder):
        return found
    for name in sorted(os.listdir(folder)):
        match = STEP_FILE_RE.match(name)
        if match and name.startswith(prefix + "_step_"):
            found[int(match.group(1))] = os.path.join(folder, name)
    return found


def step_file_name(prefix, step):
    return "%s_step_%04d.csv" % (prefix, step)


def latest_at_or_before(available_steps, step):
    """Largest key <= step, or None."""
    best = None
    for candidate in available_steps:
        if candidate <= step and (best is None or candidate > best):
            best = candidate
    return best


def select_frames(steps, max_frames):
    """Every k-th step with k = ceil(n / max_frames), always ending on the last step."""
    steps = list(steps)
    if max_frames < 1:
        raise ValueError("max_frames must be >= 1")
    if len(steps) <= max_frames:
        return steps
    stride = int(math.ceil(len(steps) / float(max_frames)))
    chosen = steps[::stride]
    if chosen[-1] != steps[-1]:
        if len(chosen) >= max_frames:
            chosen[-1] = steps[-1]
        else:
            chosen.append(steps[-1])
    return chosen


class Run:
    """Everything read from a run directory, validated."""

    def __init__(self, directory):
        if not os.path.isdir(directory):
            raise RunError("%s: run directory does not exist" % directory)
        self.directory = directory
        path = lambda *parts: os.path.join(directory, *parts)
        self.info = load_run_json(path("run.json"))
        self.grid = load_grid_json(path("fields", "grid.json"))
        self.true_hazard = read_field(path("fields", "true_hazard.csv"), self.grid)
        self.sdf = read_field(path("fields", "sdf.csv"), self.grid)
        self.executed = read_table(path("executed.csv"), RUN_COLUMNS["executed.csv"], ("step",))
        self.samples = read_table(path("samples.csv"), RUN_COLUMNS["samples.csv"], ("step",))
        self.triggers = read_table(path("triggers.csv"), RUN_COLUMNS["triggers.csv"], ("step",),
                                   required=False)
        self.steps = read_table(path("steps.csv"), RUN_COLUMNS["steps.csv"],
                                ("step", "num_samples", "replanned"))
        # Cautious mode: the certified set's area per step (docs/run_directory.md).
        self.cautious = self.info["planner"].lower() == "cautious"
        self.certified_area = (read_table(path("steps.csv"), ("certified_area_m2",))["certified_area_m2"]
                               if self.cautious else None)
        metrics_path = path("metrics.json")
        self.metrics = read_json(metrics_path) if os.path.exists(metrics_path) else None

        step_values = self.steps["step"]
        if step_values.size == 0:
            raise RunError("%s: no rows" % path("steps.csv"))
        if np.any(np.diff(step_values) <= 0):
            raise RunError("%s: column step must be strictly increasing" % path("steps.csv"))
        if self.executed["step"].size == 0:
            raise RunError("%s: no rows" % path("executed.csv"))
        self.step_list = [int(s) for s in step_values]
        self.first_step = self.step_list[0]
        self.last_step = self.step_list[-1]
        for snapshot in self.info["snapshot_steps"]:
            if snapshot not in self.step_list:
                raise RunError("%s: snapshot step %d is not a step in steps.csv (%d..%d)" %
                               (path("run.json"), snapshot, self.first_step, self.last_step))

        self.belief_files = list_step_files(path("fields"), "belief")
        self.plan_files = list_step_files(path("plans"), "plan")
        for step in sorted({self.first_step, self.last_step} | set(self.info["snapshot_steps"])):
            if step not in self.belief_files:
                raise RunError("%s: missing file (belief of step %d, needed for a figure)" %
                               (path("fields", step_file_name("belief", step)), step))
        if latest_at_or_before(self.plan_files, self.first_step) is None:
            raise RunError("%s: missing file (the initial plan)" %
                           path("plans", step_file_name("plan", self.first_step)))

        g = self.grid
        self.xs = g["x0"] + g["dx"] * np.arange(g["nx"])
        self.ys = g["y0"] + g["dx"] * np.arange(g["ny"])
        self._plans = {}
        # Executed path arc length, used by the summary and to place triggers on it.
        ex, ey = self.executed["x"], self.executed["y"]
        self.arc_length = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(ex), np.diff(ey)))))

    def belief_step_for(self, step):
        """Step of the latest belief file at or before step (the first one if none is)."""
        used = latest_at_or_before(self.belief_files, step)
        return min(self.belief_files) if used is None else used

    def belief(self, step):
        """(belief grid, step of the file used) for the latest belief at or before step."""
        used = self.belief_step_for(step)
        return read_field(self.belief_files[used], self.grid), used

    def plan(self, step):
        used = latest_at_or_before(self.plan_files, step)
        if used is None:
            return None, None
        if used not in self._plans:
            table = read_table(self.plan_files[used], RUN_COLUMNS["plan"])
            # No rows: the planner had no plan at that step (e.g. the mission ended at its start).
            self._plans[used] = table if table["x"].size > 0 else None
        return self._plans[used], used

    def step_row(self, step):
        index = self.step_list.index(step)
        return {name: values[index] for name, values in self.steps.items()}

    def executed_until(self, step):
        """Index one past the last executed row with step <= given step (at least 1)."""
        mask = self.executed["step"] <= step
        count = int(np.nonzero(mask)[0].max()) + 1 if np.any(mask) else 1
        return count


# ----------------------------------------------------------------------------------------
# Drawing
# ----------------------------------------------------------------------------------------


def belief_colormap():
    # Light at low risk so the black path and red plan stay readable over safe regions;
    # stops short of YlGnBu's darkest navy for the same reason at high risk.
    base = plt.get_cmap("YlGnBu")
    return LinearSegmentedColormap.from_list("riskplan_belief", base(np.linspace(0.02, 0.88, 256)))


def belief_label(info):
    metric = info["risk_metric"].lower()
    beta = "%g" % info["beta"]
    if metric == "cvar":
        return r"belief $r_\beta = \mathrm{CVaR}_{%s}[\hat g]$" % beta
    if metric == "var":
        return r"belief $r_\beta = \mathrm{VaR}_{%s}[\hat g]$" % beta
    if metric in ("mean", "expectation"):
        return r"belief mean $\mu[\hat g]$"
    return "belief risk (%s, beta = %s)" % (info["risk_metric"], beta)


def planner_label(info):
    return PLANNER_LABELS.get(info["planner"].lower(), info["planner"])


class Layout:
    """Fixed axes rectangles (inches) so every frame has the same size and the legend sits
    below the map, never over the path."""

    def __init__(self, info, width_in=6.0):
        span = info["bounds_max"] - info["bounds_min"]
        aspect = span[1] / span[0]
        left, right, top, bottom = 0.62, 1.12, 0.62, 1.22
        map_w = width_in - left - right
        map_h = map_w * aspect
        if map_h > 5.0:  # tall world: keep the figure from growing without bound
            map_h = 5.0
            map_w = map_h / aspect
        elif map_h < 2.0:
            map_h = 2.0
            map_w = map_h / aspect
            width_in = max(width_in, map_w + left + right)
        self.width = width_in
        self.height = top + map_h + bottom
        # Centre the map horizontally in the space left of the colour bar column.
        map_left = left + (width_in - left - right - map_w) / 2.0
        self.map_rect = (map_left / self.width, bottom / self.height, map_w / self.width,
                         map_h / self.height)
        self.cbar_rect = ((map_left + map_w + 0.3) / self.width, bottom / self.height,
                          0.15 / self.width, map_h / self.height)
        self.legend_anchor = (0.5, 0.01)


class Scene:
    """Static quantities shared by every figure of a run."""

    def __init__(self, run, belief_range):
        self.run = run
        info = run.info
        self.layout = Layout(info)
        true_max = float(run.true_hazard.max())
        true_min = float(run.true_hazard.min())
        low = min(0.0, true_min, belief_range[0])
        high = max(true_max, belief_range[1], info["alpha"])
        if high - low < 1e-9:
            high = low + 1.0
        # A slightly negative belief (μ < 0 next to samples) should not cost a colour band:
        # levels start at 0 then and contourf's extend="both" colours what lies outside.
        if low < 0.0 and -low < 0.05 * (high - low):
            low = 0.0
        self.levels = MaxNLocator(nbins=12, steps=[1, 2, 2.5, 5, 10]).tick_values(low, high)
        # Grey lines at the same levels as the colours (so the two read against each other),
        # skipping the lowest level: g ≈ 0 over most of the map would draw noise there.
        self.true_levels = [v for v in self.levels[1:] if true_min < v < true_max]
        self.cmap = belief_colormap()
        # Values sit at cell centres; repeating the edge values out to the cell edges makes the
        # fields cover the whole grid instead of stopping dx/2 short of it.
        half = 0.5 * run.grid["dx"]
        xs = np.concatenate(([run.xs[0] - half], run.xs, [run.xs[-1] + half]))
        ys = np.concatenate(([run.ys[0] - half], run.ys, [run.ys[-1] + half]))
        self.X, self.Y = np.meshgrid(xs, ys)
        self.true_hazard = self.pad(run.true_hazard)
        self.sdf = self.pad(run.sdf)
        self.has_obstacles = bool(np.any(run.sdf <= 0.0))
        self.has_triggers = run.triggers["step"].size > 0

    @staticmethod
    def pad(field):
        return np.pad(field, 1, mode="edge")

    def legend_handles(self, with_plan):
        info = self.run.info
        handles = [
            Line2D([], [], color="0.55", lw=0.8, label=r"true hazard $g$ (levels)"),
            Line2D([], [], color=TRUE_ALPHA_COLOUR, lw=1.5, ls="--",
                   label=r"$g = \alpha$ (true), $\alpha$ = %g" % info["alpha"]),
            Line2D([], [], color=BELIEF_ALPHA_COLOUR, lw=1.8,
                   label=(r"certified set boundary ($r_\beta = \alpha$)" if self.run.cautious
                          else r"$r_\beta = \alpha$ (belief)")),
        ]
        if self.has_obstacles:
            handles.append(Patch(facecolor=OBSTACLE_COLOUR, edgecolor="black", label="obstacle"))
        if with_plan:
            handles.append(Line2D([], [], color=PLAN_COLOUR, lw=1.8, label="current plan"))
        handles.append(Line2D([], [], color=PATH_COLOUR, lw=1.8, label="traversed path"))
        handles.append(Line2D([], [], ls="", marker="o", ms=3.5, mfc="white", mec="black",
                              mew=0.5, label="GP samples"))
        handles.append(Line2D([], [], ls="", marker="o", ms=7, mfc=START_COLOUR, mec="black",
                              label="start"))
        handles.append(Line2D([], [], ls="", marker="s", ms=7, mfc=GOAL_COLOUR, mec="black",
                              label="goal"))
        if self.has_triggers:
            handles.append(Line2D([], [], ls="", marker="*", ms=10, mfc=PLAN_COLOUR, mec="black",
                                  mew=0.5, label="replanning trigger"))
        return handles


def draw_state(fig, scene, step, kind, belief, belief_step):
    """Draws the map at a step. kind: "initial", "snapshot", "final" or "frame"."""
    run = scene.run
    info = run.info
    layout = scene.layout
    fig.clf()
    belief = scene.pad(belief)
    ax = fig.add_axes(layout.map_rect)
    cax = fig.add_axes(layout.cbar_rect)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "no contour levels" on flat fields is expected
        filled = ax.contourf(scene.X, scene.Y, belief, levels=scene.levels, cmap=scene.cmap,
                             extend="both", zorder=0)
        if belief.min() < info["alpha"] < belief.max():
            ax.contour(scene.X, scene.Y, belief, levels=[info["alpha"]],
                       colors=[BELIEF_ALPHA_COLOUR], linewidths=1.8, zorder=3)
        if scene.true_levels:
            greys = plt.get_cmap("Greys")(np.linspace(0.45, 0.9, len(scene.true_levels)))
            ax.contour(scene.X, scene.Y, scene.true_hazard, levels=scene.true_levels,
                       colors=greys, linewidths=0.7, zorder=2)
        if scene.true_hazard.min() < info["alpha"] < scene.true_hazard.max():
            ax.contour(scene.X, scene.Y, scene.true_hazard, levels=[info["alpha"]],
                       colors=[TRUE_ALPHA_COLOUR], linewidths=1.5, linestyles="--", zorder=2.5)
        if scene.has_obstacles:
            ax.contourf(scene.X, scene.Y, scene.sdf, levels=[scene.sdf.min() - 1.0, 0.0],
                        colors=[OBSTACLE_COLOUR], zorder=3.5)
            ax.contour(scene.X, scene.Y, scene.sdf, levels=[0.0], colors=["black"],
                       linewidths=0.8, zorder=3.6)

    cbar = fig.colorbar(filled, cax=cax)
    cbar.set_label(belief_label(info), fontsize=9)
    cbar.ax.tick_params(labelsize=8)
    cbar.ax.axhline(info["alpha"], color=BELIEF_ALPHA_COLOUR, lw=2.0)
    cbar.ax.annotate(r"$\alpha$", xy=(0.0, info["alpha"]), xycoords=cbar.ax.get_yaxis_transform(),
                     xytext=(-3, 0), textcoords="offset points", ha="right", va="center",
                     fontsize=9, color=BELIEF_ALPHA_COLOUR, annotation_clip=False)

    # Samples and triggers up to this step.
    sample_mask = run.samples["step"] <= step
    ax.scatter(run.samples["x"][sample_mask], run.samples["y"][sample_mask], s=7, c="white",
               edgecolors="black", linewidths=0.45, zorder=6)

    with_plan = kind != "final"
    end = run.executed_until(step)
    ex, ey = run.executed["x"][:end], run.executed["y"][:end]
    robot_x, robot_y = ex[-1], ey[-1]
    robot_theta = run.executed["theta"][end - 1]
    if with_plan:
        plan, _ = run.plan(step)
        if plan is not None:
            px, py = plan["x"], plan["y"]
            # A plan from an earlier step is shown from its point nearest the robot onward.
            nearest = int(np.argmin(np.hypot(px - robot_x, py - robot_y)))
            ax.plot(px[nearest:], py[nearest:], color=PLAN_COLOUR, lw=1.8, zorder=5,
                    solid_capstyle="round")
    ax.plot(ex, ey, color=PATH_COLOUR, lw=1.8, zorder=5.5, solid_capstyle="round")

    if scene.has_triggers:
        trigger_mask = run.triggers["step"] <= step
        ax.scatter(run.triggers["x"][trigger_mask], run.triggers["y"][trigger_mask],
                   marker="*", s=130, c=PLAN_COLOUR, edgecolors="black", linewidths=0.5,
                   zorder=8)

    start, goal = info["start"], info["goal"]
    ax.plot(start[0], start[1], ls="", marker="o", ms=8, mfc=START_COLOUR, mec="black",
            zorder=7)
    ax.plot(goal[0], goal[1], ls="", marker="s", ms=8, mfc=GOAL_COLOUR, mec="black", zorder=7)

    # The robot: its footprint circle and, for the car, its heading.
    if info["robot_radius"] > 0.0:
        # Unfilled, so the start/goal markers stay visible under it.
        ax.add_patch(Circle((robot_x, robot_y), info["robot_radius"], facecolor="none",
                            edgecolor="black", lw=1.3, zorder=9))
    else:
        ax.plot(robot_x, robot_y, ls="", marker="o", ms=5, mfc="white", mec="black", zorder=9)
    if info["robot"].lower() == "car":
        span = float(np.min(info["bounds_max"] - info["bounds_min"]))
        length = max(2.2 * info["robot_radius"], 0.06 * span)
        ax.annotate("", xy=(robot_x + length * math.cos(robot_theta),
                            robot_y + length * math.sin(robot_theta)),
                    xytext=(robot_x, robot_y),
                    arrowprops=dict(arrowstyle="-|>", color="black", lw=1.3, mutation_scale=10),
                    zorder=10)

    ax.set_xlim(info["bounds_min"][0], info["bounds_max"][0])
    ax.set_ylim(info["bounds_min"][1], info["bounds_max"][1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]", fontsize=9)
    ax.set_ylabel("y [m]", fontsize=9)
    ax.tick_params(labelsize=8)

    row = run.step_row(step)
    n_triggers = int(np.count_nonzero(run.triggers["step"] <= step))
    heading = {
        "initial": "Initial plan",
        "final": "Traversed trajectory",
    }.get(kind, "Step %d of %d" % (step, run.last_step))
    if kind != "initial" and scene.has_triggers:
        heading += " (%d replanning trigger%s)" % (n_triggers, "" if n_triggers == 1 else "s")
    n_samples = int(np.count_nonzero(sample_mask))
    details = "%s, %s robot, t = %.2f s, %d GP sample%s" % (
        planner_label(info), info["robot"], row["t"], n_samples, "" if n_samples == 1 else "s")
    if belief_step != step:
        details += ", belief of step %d" % belief_step
    ax.set_title("%s: %s\n%s" % (info["scenario"], heading, details), fontsize=9.5)

    fig.legend(handles=scene.legend_handles(with_plan), loc="lower center",
               bbox_to_anchor=layout.legend_anchor, ncol=4, fontsize=7.5, frameon=False,
               handlelength=1.8, columnspacing=1.2, handletextpad=0.5, borderaxespad=0.2)
    return ax


def save_png(fig, path, dpi):
    fig.savefig(path, dpi=dpi, metadata={"Software": None})


def flatten_metrics(data, prefix=""):
    items = []
    for key in data:
        value = data[key]
        name = prefix + str(key)
        if isinstance(value, dict):
            items.extend(flatten_metrics(value, name + "."))
        elif isinstance(value, float):
            items.append((name, "%.4g" % value))
        elif isinstance(value, list):
            text = json.dumps(value)
            items.append((name, text if len(text) <= 28 else text[:25] + "..."))
        else:
            items.append((name, str(value)))
    return items


def draw_summary(run, path):
    info = run.info
    fig = plt.figure(figsize=(10.0, 7.8))
    grid = fig.add_gridspec(3, 2, width_ratios=[3.0, 1.25], hspace=0.55,
                            wspace=0.2 if run.cautious else 0.08,
                            left=0.08, right=0.98, top=0.9, bottom=0.08)
    ax_hazard = fig.add_subplot(grid[0, 0])
    ax_risk = fig.add_subplot(grid[1, 0])
    ax_time = fig.add_subplot(grid[2, 0], sharex=ax_risk)
    ax_text = fig.add_subplot(grid[:, 1])
    alpha = info["alpha"]

    s = run.arc_length
    g = run.executed["true_hazard"]
    ax_hazard.plot(s, g, color="black", lw=1.4, label=r"true hazard $g$ on executed path")
    if np.any(g > alpha):
        ax_hazard.fill_between(s, alpha, g, where=g > alpha, color=PLAN_COLOUR, alpha=0.35,
                               interpolate=True, lw=0, label=r"$g > \alpha$")
    ax_hazard.axhline(alpha, color=PLAN_COLOUR, ls="--", lw=1.2,
                      label=r"$\alpha$ = %g" % alpha)
    if run.triggers["step"].size:
        # Place each trigger on the path at its nearest executed point.
        ex, ey = run.executed["x"], run.executed["y"]
        idx = [int(np.argmin(np.hypot(ex - tx, ey - ty)))
               for tx, ty in zip(run.triggers["x"], run.triggers["y"])]
        ax_hazard.plot(s[idx], g[idx], ls="", marker="*", ms=10, mfc=PLAN_COLOUR, mec="black",
                       mew=0.5, label="replanning trigger", clip_on=False, zorder=5)
        for number, trigger_step in enumerate(run.triggers["step"]):
            for axis in (ax_risk, ax_time):
                axis.axvline(trigger_step, color=PLAN_COLOUR, ls=":", lw=1.0, zorder=0,
                             label="replanning trigger" if number == 0 else None)
    peak = int(np.argmax(g))
    ax_hazard.annotate("max %.3g" % g[peak], xy=(s[peak], g[peak]), xytext=(0, 6),
                       textcoords="offset points", ha="center", fontsize=8)
    ax_hazard.set_xlabel("arc length along executed path [m]")
    ax_hazard.set_ylabel(r"$g$")
    ax_hazard.set_xlim(0.0, max(s[-1], 1e-9))
    ax_hazard.set_ylim(min(0.0, g.min()), max(g.max(), alpha) * 1.18 + 1e-9)
    ax_hazard.set_title("True hazard along the executed path", fontsize=10)
    ax_hazard.legend(fontsize=7.5, loc="upper left", framealpha=0.9)
    ax_hazard.grid(alpha=0.3)

    steps = run.steps["step"]
    replanned = run.steps["replanned"] != 0
    ax_risk.plot(steps, run.steps["max_plan_risk"], color="#1f77b4", lw=1.3,
                 marker="o" if steps.size <= 60 else None, ms=3,
                 label=r"max $r_\beta$ on current plan")
    ax_risk.axhline(alpha, color=PLAN_COLOUR, ls="--", lw=1.2, label=r"$\alpha$ = %g" % alpha)
    if run.cautious:
        # The certified set grows as the robot senses: its area, on its own axis.
        ax_area = ax_risk.twinx()
        ax_area.plot(steps, run.certified_area, color="#2ca02c", lw=1.3, label="certified area")
        ax_area.set_ylabel(r"certified area [m$^2$]", color="#2ca02c")
        ax_area.set_ylim(0.0, 1.15 * max(float(run.certified_area.max()), 1e-9))
        ax_area.legend(fontsize=7.5, loc="lower right", framealpha=0.9)
    ax_risk.set_ylabel(r"belief $r_\beta$")
    ax_risk.set_title("Predicted risk of the plan per step", fontsize=10)
    ax_risk.legend(fontsize=7.5, loc="best", framealpha=0.9)
    ax_risk.grid(alpha=0.3)
    ax_risk.tick_params(labelbottom=True)
    ax_risk.set_xlabel("step")

    times = run.steps["planning_time_ms"]
    if np.any(~replanned):
        ax_time.bar(steps[~replanned], times[~replanned], width=0.8, color="0.6",
                    label="kept plan")
    if np.any(replanned):
        ax_time.bar(steps[replanned], times[replanned], width=0.8, color=PLAN_COLOUR,
                    label="replanned")
    positive = times[times > 0]
    if positive.size and positive.max() > 100.0 * positive.min():
        # Replans (seconds) and plan checks (ms) differ by orders of magnitude.
        ax_time.set_yscale("log")
        ax_time.set_ylim(0.5 * positive.min(), 30.0 * positive.max())
        ax_time.yaxis.set_major_locator(LogLocator(base=10.0, numticks=12))
    elif positive.size:
        ax_time.set_ylim(0.0, 1.35 * positive.max())  # headroom for the legend
    ax_time.set_xlabel("step")
    ax_time.set_ylabel("planning time [ms]")
    ax_time.set_title("Planning time per step (total %.3g s)" % (times.sum() / 1000.0),
                      fontsize=10)
    ax_time.legend(fontsize=7.5, loc="upper right", framealpha=0.9, ncol=3)
    ax_time.grid(alpha=0.3, axis="y")
    ax_time.xaxis.set_major_locator(MaxNLocator(integer=True))

    ax_text.axis("off")
    lines = [
        ("scenario", info["scenario"]),
        ("planner", planner_label(info)),
        ("robot", info["robot"]),
        ("risk", "%s, beta = %g" % (info["risk_metric"], info["beta"])),
        ("alpha", "%g" % alpha),
        ("steps", "%d" % len(run.step_list)),
        ("path length [m]", "%.4g" % s[-1]),
        ("max g on path", "%.4g" % g.max()),
        ("triggers", "%d" % run.triggers["step"].size),
    ]
    text = "\n".join("%s: %s" % item for item in lines)
    if run.metrics:
        metrics = flatten_metrics(run.metrics)
        if len(metrics) > 32:
            metrics = metrics[:31] + [("...", "%d more" % (len(metrics) - 31))]
        text += "\n\nmetrics.json\n" + "\n".join("%s: %s" % item for item in metrics)
    ax_text.text(0.02, 1.0, text, transform=ax_text.transAxes, va="top", ha="left",
                 fontsize=8, family="monospace",
                 bbox=dict(boxstyle="round,pad=0.5", facecolor="0.96", edgecolor="0.6"))
    fig.suptitle("%s: run summary (%s, %s robot)" % (info["scenario"], planner_label(info),
                                                     info["robot"]), fontsize=12)
    save_png(fig, path, FIGURE_DPI)
    plt.close(fig)


# ----------------------------------------------------------------------------------------
# Main
# ----------------------------------------------------------------------------------------


def parse_args(argv):
    parser = argparse.ArgumentParser(
        prog=PROG, description="Figures and animation for a riskplan run directory "
        "(contract: docs/run_directory.md).")
    parser.add_argument("directory", metavar="DIR", help="run directory")
    parser.add_argument("--no-animation", action="store_true", help="skip animation.gif")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    parser.add_argument("--max-frames", type=int, default=DEFAULT_MAX_FRAMES,
                        help="at most this many animation frames (default %(default)s)")
    args = parser.parse_args(argv)
    if args.max_frames < 1:
        parser.error("--max-frames must be >= 1")
    return args


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    say = (lambda message: None) if args.quiet else (lambda message: print(message, flush=True))
    try:
        return render(args, say)
    except RunError as error:
        sys.stderr.write("%s: error: %s\n" % (PROG, error))
        return 2


def render(args, say):
    run = Run(args.directory)
    info = run.info
    want_animation = info["animation"] and not args.no_animation
    # The frames are chosen (and their beliefs enter the colour scale) with or without the
    # animation, so the PNGs do not depend on --no-animation.
    frames = select_frames(run.step_list, args.max_frames)
    say("plot_run: %s, %s, %d steps (%d..%d), %d snapshot(s)%s" %
        (info["scenario"], planner_label(info), len(run.step_list), run.first_step,
         run.last_step, len(info["snapshot_steps"]),
         (", %d animation frames" % len(frames)) if want_animation else ", no animation"))

    # First pass: read (and so validate) every belief a figure or frame uses, for one colour
    # scale over the whole run. Nothing is written before the inputs are known to be good.
    figure_steps = sorted({run.first_step, run.last_step} | set(info["snapshot_steps"]))
    low, high = math.inf, -math.inf
    for s in sorted({run.belief_step_for(s) for s in figure_steps + frames}):
        field, _ = run.belief(s)
        low, high = min(low, float(field.min())), max(high, float(field.max()))
    for s in set(figure_steps + frames):
        run.plan(s)
    scene = Scene(run, (low, high))

    figures_dir = os.path.join(args.directory, "figures")
    os.makedirs(figures_dir, exist_ok=True)
    jobs = [("initial.png", run.first_step, "initial")]
    jobs += [("step_%04d.png" % s, s, "snapshot") for s in info["snapshot_steps"]]
    jobs += [("final.png", run.last_step, "final")]
    total = len(jobs) + 1
    fig = plt.figure(figsize=(scene.layout.width, scene.layout.height))
    for number, (name, step, kind) in enumerate(jobs, start=1):
        belief, belief_step = run.belief(step)
        draw_state(fig, scene, step, kind, belief, belief_step)
        save_png(fig, os.path.join(figures_dir, name), FIGURE_DPI)
        say("figures: %d/%d %s" % (number, total, os.path.join(figures_dir, name)))
    summary_path = os.path.join(figures_dir, "summary.png")
    draw_summary(run, summary_path)
    say("figures: %d/%d %s" % (total, total, summary_path))

    if want_animation:
        gif_path = os.path.join(args.directory, "animation.gif")
        writer = CompactPillowWriter(fps=1000.0 / FRAME_MS)
        with writer.saving(fig, gif_path, dpi=FRAME_DPI):
            for number, step in enumerate(frames, start=1):
                belief, belief_step = run.belief(step)
                kind = "final" if step == run.last_step else "frame"
                draw_state(fig, scene, step, kind, belief, belief_step)
                writer.grab_frame()
                if step == run.last_step:
                    for _ in range(FINAL_HOLD_FRAMES):
                        writer.grab_frame()
                if number == len(frames) or number % 10 == 0:
                    say("animation: frame %d/%d (step %d)" % (number, len(frames), step))
        say("animation: wrote %s (%.0f kB)" % (gif_path, os.path.getsize(gif_path) / 1024.0))
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
