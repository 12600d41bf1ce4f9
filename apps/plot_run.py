#!/usr/bin/python3
"""Figures and animation for one riskplan run directory (the paper's Fig. 1 / Fig. 2 style).

Usage:  /usr/bin/python3 apps/plot_run.py DIR [--no-animation] [--quiet] [--max-frames N]
            [--format png|pdf|svg[,...]] [--color-range LO HI] [--panels KIND=LIST]

Needs Debian's python3-matplotlib and python3-numpy (hence /usr/bin/python3). Runs headless.
Exit status: 0 on success, 2 when DIR or a file in it is missing or malformed (the message
names the file), or an option is bad (a --panels trigger the run never reached names the ones
it did), 3 when matplotlib/numpy cannot be imported.

The run directory it reads is specified in docs/run_directory.md ("The plotting contract"):
the files, columns and conventions checked below, written by sim/src/run_output.cpp.

OUTPUTS (FMT: each format of --format, default png)
  DIR/figures/initial.FMT        first step: initial belief and initial plan
  DIR/figures/step_NNNN.FMT      one per snapshot step
  DIR/figures/final.FMT          last step: whole traversed path, final belief, no plan
  DIR/figures/summary.FMT        g along the executed path vs arc length (with α), max plan
                                 risk per step (with α), planning time per step, metrics
  DIR/figures/panels.FMT         with --panels: the paper's Fig. 1 / Fig. 2 layout, one map
                                 per chosen snapshot, one colour bar
  DIR/figures/gp_fields.FMT      the GP's mean μ and σ after the last step, when the run
                                 has fields/mean_step_NNNN.csv and sigma_step_NNNN.csv for it
  DIR/animation.gif              one frame per step (every k-th step when there are more
                                 than --max-frames, default 150; the last step always)
Every map of a run shares one colour scale: the run's range, or LO..HI with --color-range.
Figures are deterministic: no timestamps, no Software/Creator tags in the files.

Drawing convention (one for both planners; the paper swaps them between its two figures):
the current plan is red, the traversed path black. True hazard g: grey level-set lines,
dashed darker grey at g = α. Belief: filled coloured level sets with a colour bar, magenta
line at r_β = α. Obstacles filled dark. GP samples: small white dots. Triggers: red stars.
"""

import argparse
import copy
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
STEP_FILE_RE = re.compile(r"^(?:belief|mean|sigma|plan)_step_(\d+)\.csv$")
FIGURE_FORMATS = ("png", "pdf", "svg")
PANEL_KINDS = ("triggers", "steps", "times")
PANEL_END = "end"
PANELS_PER_ROW = 4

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


def has_column(path, name):
    """Whether the CSV file's header names the column (False for a missing file)."""
    if not os.path.isfile(path):
        return False
    try:
        with open(path, "r", encoding="utf-8", newline="") as stream:
            for row in csv.reader(stream):
                if any(cell.strip() for cell in row):
                    return name in [cell.strip() for cell in row]
    except (OSError, UnicodeDecodeError) as error:
        raise RunError("%s: cannot read: %s" % (path, error))
    return False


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


def parse_panel_spec(text):
    """"triggers=0,2,4,end" -> ("triggers", [0, 2, 4, "end"]); steps=K,… (integers), times=T,…
    (seconds). "end" is the end of the run (the traversed trajectory). Raises ValueError."""
    kind, sep, values = text.partition("=")
    kind = kind.strip()
    if not sep or kind not in PANEL_KINDS:
        raise ValueError("expected triggers=K,..., steps=K,... or times=T,... (got '%s')" % text)
    chosen = []
    for token in values.split(","):
        token = token.strip()
        if token == PANEL_END:
            chosen.append(PANEL_END)
            continue
        try:
            value = float(token) if kind == "times" else int(token)
        except ValueError:
            raise ValueError("%s: '%s' is neither %s nor \"end\"" % (
                kind, token, "a time in s" if kind == "times" else "an integer"))
        if (kind == "times" and not math.isfinite(value)) or value < 0:
            raise ValueError("%s: '%s' must be a number >= 0" % (kind, token))
        chosen.append(value)
    if len(chosen) > 3 * PANELS_PER_ROW:
        raise ValueError("at most %d panels" % (3 * PANELS_PER_ROW))
    return kind, chosen


def select_panels(run, kind, values):
    """The steps of the panels asked for: [{"step", "kind" ("initial", "snapshot", "final"),
    "title"}]. triggers=K is the step at which BIT*'s K-th replanning trigger fired (0: the
    initial plan); steps=K that step; times=T the last step at or before T s. Raises RunError
    for a trigger, step or time the run does not have, naming those it has."""
    spec = "--panels %s=%s" % (kind, ",".join(str(v) for v in values))
    times = run.steps["t"]
    panels = []
    for value in values:
        if value == PANEL_END:
            step = run.last_step
        elif kind == "triggers":
            if value == 0:
                step = run.first_step
            elif value <= len(run.trigger_steps):
                step = run.trigger_steps[value - 1]
            elif not run.trigger_steps:
                raise RunError("%s: the run has no replanning triggers (planner %s); only 0 "
                               "(the initial plan) and end are available, or use --panels "
                               "steps=... or times=..." % (spec, run.info["planner"]))
            else:
                available = ", ".join(["0 (initial plan, step %d)" % run.first_step] + [
                    "%d (step %d)" % (k, s) for k, s in enumerate(run.trigger_steps, start=1)])
                raise RunError("%s: the run reached %d replanning trigger%s, not %d; available: "
                               "%s, end" % (spec, len(run.trigger_steps),
                                            "" if len(run.trigger_steps) == 1 else "s", value,
                                            available))
        elif kind == "steps":
            if value not in run.step_list:
                raise RunError("%s: step %d is not a step of the run (steps %d..%d in steps.csv)"
                               % (spec, value, run.first_step, run.last_step))
            step = value
        else:
            if not times[0] - 1e-9 <= value <= times[-1] + 1e-9:
                raise RunError("%s: t = %g s is outside the run (%g..%g s)" %
                               (spec, value, times[0], times[-1]))
            step = run.step_list[int(np.nonzero(times <= value + 1e-9)[0].max())]
        if step not in run.belief_files:
            raise RunError("%s: missing file (belief of step %d, needed for a panel)" % (
                os.path.join(run.directory, "fields", step_file_name("belief", step)), step))
        row = run.step_row(step)
        triggers = sum(1 for s in run.trigger_steps if s <= step)
        if value == PANEL_END:
            draw_kind, heading = "final", "Traversed trajectory"
        elif step == run.first_step:
            draw_kind, heading = "initial", "Initial plan"
        elif kind == "triggers":
            draw_kind = "snapshot"
            heading = "After %d replanning trigger%s" % (value, "" if value == 1 else "s")
        elif kind == "times":
            draw_kind, heading = "snapshot", "At t = %g s" % value
        else:
            draw_kind, heading = "snapshot", "Step %d" % step
            if run.trigger_steps:
                heading += " (%d trigger%s)" % (triggers, "" if triggers == 1 else "s")
        samples = int(row["num_samples"])
        title = "%s\nt = %.1f s, step %d, %d sample%s" % (heading, row["t"], step, samples,
                                                           "" if samples == 1 else "s")
        panels.append({"step": step, "kind": draw_kind, "title": title})
    return panels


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
        self.mean_files = list_step_files(path("fields"), "mean")
        self.sigma_files = list_step_files(path("fields"), "sigma")
        self.plan_files = list_step_files(path("plans"), "plan")
        for step in sorted({self.first_step, self.last_step} | set(self.info["snapshot_steps"])):
            if step not in self.belief_files:
                raise RunError("%s: missing file (belief of step %d, needed for a figure)" %
                               (path("fields", step_file_name("belief", step)), step))
        if latest_at_or_before(self.plan_files, self.first_step) is None:
            raise RunError("%s: missing file (the initial plan)" %
                           path("plans", step_file_name("plan", self.first_step)))

        self.trigger_steps = self._trigger_steps(path("steps.csv"))

        g = self.grid
        self.xs = g["x0"] + g["dx"] * np.arange(g["nx"])
        self.ys = g["y0"] + g["dx"] * np.arange(g["ny"])
        self._plans = {}
        # Executed path arc length, used by the summary and to place triggers on it.
        ex, ey = self.executed["x"], self.executed["y"]
        self.arc_length = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(ex), np.diff(ey)))))

    def _trigger_steps(self, steps_path):
        """Step of trigger 1, 2, …: from steps.csv's trigger_count where the run has it (the
        count up to and including each step), else from triggers.csv (one row per trigger)."""
        if has_column(steps_path, "trigger_count"):
            counts = read_table(steps_path, ("trigger_count",), ("trigger_count",))["trigger_count"]
            found, previous = [], 0
            for step, count in zip(self.step_list, counts):
                if count < previous:
                    raise RunError("%s: column trigger_count decreases at step %d" %
                                   (steps_path, step))
                found += [step] * int(count - previous)
                previous = count
            return found
        return sorted(int(s) for s in self.triggers["step"])

    def gp_fields(self, step):
        """(μ grid, σ grid) of the step, or None when the run has not both files."""
        if step not in self.mean_files or step not in self.sigma_files:
            return None
        return (read_field(self.mean_files[step], self.grid),
                read_field(self.sigma_files[step], self.grid))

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


def colour_levels(data_range, fixed=None):
    """Levels of the filled maps. fixed (LO, HI): exactly LO..HI, whatever the data (values
    outside take the end colours, contourf's extend="both"); else nice levels over
    data_range, from 0 when the field is only slightly negative."""
    locator = MaxNLocator(nbins=12, steps=[1, 2, 2.5, 5, 10])
    if fixed is not None:
        low, high = float(fixed[0]), float(fixed[1])
        inner = [v for v in locator.tick_values(low, high) if low < v < high]
        return np.array([low] + inner + [high])
    low, high = data_range
    if high - low < 1e-9:
        high = low + 1.0
    # A slightly negative belief (μ < 0 next to samples) should not cost a colour band:
    # levels start at 0 then and contourf's extend="both" colours what lies outside.
    if low < 0.0 and -low < 0.05 * (high - low):
        low = 0.0
    return locator.tick_values(low, high)


def obstacles_only(sdf):
    """The SDF with the world's own edge taken out: cells on the border read sdf <= 0 (the
    bounds are a wall), which drew dark corner slivers and an "obstacle" legend entry for a
    world without obstacles. A border cell whose inward neighbour is free takes that
    neighbour's distance; one next to a real obstacle keeps its own."""
    field = np.array(sdf, dtype=float)
    for axis in (1, 0):  # columns, then rows (which then also fixes the corners)
        view = np.moveaxis(field, axis, 0)
        for edge, inward in ((0, 1), (-1, -2)):
            free = view[inward] > 0.0
            view[edge] = np.where(free, np.maximum(view[edge], view[inward]), view[edge])
    return field


def risk_text(info):
    metric = info["risk_metric"].lower()
    if metric in ("cvar", "var"):
        return r"%s$_{%g}$" % ("CVaR" if metric == "cvar" else "VaR", info["beta"])
    if metric in ("mean", "expectation"):
        return "mean"
    return info["risk_metric"]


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

    def __init__(self, run, belief_range, colour_range=None):
        """belief_range: (min, max) of the beliefs drawn; colour_range: (LO, HI) from
        --color-range, which then is the colour scale of every map exactly."""
        self.run = run
        info = run.info
        self.layout = Layout(info)
        true_max = float(run.true_hazard.max())
        true_min = float(run.true_hazard.min())
        data_range = (min(0.0, true_min, belief_range[0]),
                      max(true_max, belief_range[1], info["alpha"]))
        self.levels = colour_levels(data_range, colour_range)
        self.alpha_line = True  # the field's own α level set (magenta)
        # Grey lines at the same levels as the colours (so the two read against each other),
        # skipping the lowest level: g ≈ 0 over most of the map would draw noise there. A
        # fixed colour range narrower than g keeps g's own levels outside it, so the truth
        # reads the same whatever the colour scale.
        natural = colour_levels(data_range, None)
        outside = [v for v in natural[1:] if v < self.levels[0] or v > self.levels[-1]]
        self.true_levels = sorted(v for v in set(self.levels[1:]) | set(outside)
                                  if true_min < v < true_max)
        self.cmap = belief_colormap()
        # Values sit at cell centres; repeating the edge values out to the cell edges makes the
        # fields cover the whole grid instead of stopping dx/2 short of it.
        half = 0.5 * run.grid["dx"]
        xs = np.concatenate(([run.xs[0] - half], run.xs, [run.xs[-1] + half]))
        ys = np.concatenate(([run.ys[0] - half], run.ys, [run.ys[-1] + half]))
        self.X, self.Y = np.meshgrid(xs, ys)
        self.true_hazard = self.pad(run.true_hazard)
        sdf = obstacles_only(run.sdf)
        self.sdf = self.pad(sdf)
        self.has_obstacles = bool(np.any(sdf <= 0.0))
        self.has_triggers = run.triggers["step"].size > 0

    def for_field(self, field):
        """A copy for a field on its own scale (σ): own levels and colour map, no α line."""
        other = copy.copy(self)
        other.levels = colour_levels((0.0, float(field.max())), None)
        # Light where the GP is sure, so the path and samples stay readable there.
        other.cmap = LinearSegmentedColormap.from_list(
            "riskplan_sigma", plt.get_cmap("BuPu")(np.linspace(0.0, 0.7, 256)))
        other.alpha_line = False
        return other

    @staticmethod
    def pad(field):
        return np.pad(field, 1, mode="edge")

    def legend_handles(self, with_plan, belief_line=True):
        info = self.run.info
        handles = [
            Line2D([], [], color="0.55", lw=0.8, label=r"true hazard $g$ (levels)"),
            Line2D([], [], color=TRUE_ALPHA_COLOUR, lw=1.5, ls="--",
                   label=r"$g = \alpha$ (true), $\alpha$ = %g" % info["alpha"]),
        ]
        if belief_line:
            handles.append(Line2D([], [], color=BELIEF_ALPHA_COLOUR, lw=1.8,
                                  label=(r"certified set boundary ($r_\beta = \alpha$)"
                                         if self.run.cautious else r"$r_\beta = \alpha$ (belief)")))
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


def draw_map(ax, scene, step, kind, field, scale=1.0):
    """The map at a step on ax: the field (belief r_β, or μ) as filled level sets on the run's
    colour scale, g's level sets, obstacles, samples, plan, path, triggers, start, goal and the
    robot. kind: "initial", "snapshot", "final" or "frame". Returns the filled ContourSet (for
    the colour bar)."""
    run = scene.run
    info = run.info
    field = scene.pad(field)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "no contour levels" on flat fields is expected
        filled = ax.contourf(scene.X, scene.Y, field, levels=scene.levels, cmap=scene.cmap,
                             extend="both", zorder=0)
        if scene.alpha_line and field.min() < info["alpha"] < field.max():
            ax.contour(scene.X, scene.Y, field, levels=[info["alpha"]],
                       colors=[BELIEF_ALPHA_COLOUR], linewidths=1.8 * scale, zorder=3)
        if scene.true_levels:
            greys = plt.get_cmap("Greys")(np.linspace(0.45, 0.9, len(scene.true_levels)))
            ax.contour(scene.X, scene.Y, scene.true_hazard, levels=scene.true_levels,
                       colors=greys, linewidths=0.7 * scale, zorder=2)
        if scene.true_hazard.min() < info["alpha"] < scene.true_hazard.max():
            ax.contour(scene.X, scene.Y, scene.true_hazard, levels=[info["alpha"]],
                       colors=[TRUE_ALPHA_COLOUR], linewidths=1.5 * scale, linestyles="--",
                       zorder=2.5)
        if scene.has_obstacles:
            ax.contourf(scene.X, scene.Y, scene.sdf, levels=[scene.sdf.min() - 1.0, 0.0],
                        colors=[OBSTACLE_COLOUR], zorder=3.5)
            ax.contour(scene.X, scene.Y, scene.sdf, levels=[0.0], colors=["black"],
                       linewidths=0.8 * scale, zorder=3.6)

    # Samples and triggers up to this step.
    sample_mask = run.samples["step"] <= step
    ax.scatter(run.samples["x"][sample_mask], run.samples["y"][sample_mask], s=7 * scale ** 2,
               c="white", edgecolors="black", linewidths=0.45 * scale, zorder=6)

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
            ax.plot(px[nearest:], py[nearest:], color=PLAN_COLOUR, lw=1.8 * scale, zorder=5,
                    solid_capstyle="round")
    ax.plot(ex, ey, color=PATH_COLOUR, lw=1.8 * scale, zorder=5.5, solid_capstyle="round")

    if scene.has_triggers:
        trigger_mask = run.triggers["step"] <= step
        ax.scatter(run.triggers["x"][trigger_mask], run.triggers["y"][trigger_mask],
                   marker="*", s=130 * scale ** 2, c=PLAN_COLOUR, edgecolors="black",
                   linewidths=0.5 * scale, zorder=8)

    start, goal = info["start"], info["goal"]
    ax.plot(start[0], start[1], ls="", marker="o", ms=8 * scale, mfc=START_COLOUR, mec="black",
            zorder=7)
    ax.plot(goal[0], goal[1], ls="", marker="s", ms=8 * scale, mfc=GOAL_COLOUR, mec="black",
            zorder=7)

    # The robot: its footprint circle and, for the car, its heading.
    if info["robot_radius"] > 0.0:
        # Unfilled, so the start/goal markers stay visible under it.
        ax.add_patch(Circle((robot_x, robot_y), info["robot_radius"], facecolor="none",
                            edgecolor="black", lw=1.3 * scale, zorder=9))
    else:
        ax.plot(robot_x, robot_y, ls="", marker="o", ms=5 * scale, mfc="white", mec="black",
                zorder=9)
    if info["robot"].lower() == "car":
        span = float(np.min(info["bounds_max"] - info["bounds_min"]))
        length = max(2.2 * info["robot_radius"], 0.06 * span)
        ax.annotate("", xy=(robot_x + length * math.cos(robot_theta),
                            robot_y + length * math.sin(robot_theta)),
                    xytext=(robot_x, robot_y),
                    arrowprops=dict(arrowstyle="-|>", color="black", lw=1.3 * scale,
                                    mutation_scale=10 * scale),
                    zorder=10)

    ax.set_xlim(info["bounds_min"][0], info["bounds_max"][0])
    ax.set_ylim(info["bounds_min"][1], info["bounds_max"][1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]", fontsize=9 * min(1.0, scale + 0.1))
    ax.set_ylabel("y [m]", fontsize=9 * min(1.0, scale + 0.1))
    ax.tick_params(labelsize=8 * min(1.0, scale + 0.1))
    return filled


def add_colour_bar(fig, cax, filled, label, alpha, fontsize=9):
    cbar = fig.colorbar(filled, cax=cax)
    cbar.set_label(label, fontsize=fontsize)
    cbar.ax.tick_params(labelsize=fontsize - 1)
    cbar.ax.axhline(alpha, color=BELIEF_ALPHA_COLOUR, lw=2.0)
    cbar.ax.annotate(r"$\alpha$", xy=(0.0, alpha), xycoords=cbar.ax.get_yaxis_transform(),
                     xytext=(-3, 0), textcoords="offset points", ha="right", va="center",
                     fontsize=fontsize, color=BELIEF_ALPHA_COLOUR, annotation_clip=False)
    return cbar


def draw_state(fig, scene, step, kind, belief, belief_step):
    """Draws the map at a step as a whole figure. kind: "initial", "snapshot", "final" or
    "frame". Returns (map axes, colour bar)."""
    run = scene.run
    info = run.info
    layout = scene.layout
    fig.clf()
    ax = fig.add_axes(layout.map_rect)
    cax = fig.add_axes(layout.cbar_rect)
    filled = draw_map(ax, scene, step, kind, belief)
    cbar = add_colour_bar(fig, cax, filled, belief_label(info), info["alpha"])

    row = run.step_row(step)
    n_triggers = int(np.count_nonzero(run.triggers["step"] <= step))
    heading = {
        "initial": "Initial plan",
        "final": "Traversed trajectory",
    }.get(kind, "Step %d of %d" % (step, run.last_step))
    if kind != "initial" and scene.has_triggers:
        heading += " (%d replanning trigger%s)" % (n_triggers, "" if n_triggers == 1 else "s")
    n_samples = int(np.count_nonzero(run.samples["step"] <= step))
    details = "%s, %s robot, t = %.2f s, %d GP sample%s" % (
        planner_label(info), info["robot"], row["t"], n_samples, "" if n_samples == 1 else "s")
    if belief_step != step:
        details += ", belief of step %d" % belief_step
    ax.set_title("%s: %s\n%s" % (info["scenario"], heading, details), fontsize=9.5)

    fig.legend(handles=scene.legend_handles(kind != "final"), loc="lower center",
               bbox_to_anchor=layout.legend_anchor, ncol=4, fontsize=7.5, frameon=False,
               handlelength=1.8, columnspacing=1.2, handletextpad=0.5, borderaxespad=0.2)
    return ax, cbar


class PanelLayout:
    """Fixed rectangles (inches) of the multi-panel figure: up to PANELS_PER_ROW maps a row,
    one colour bar at the right for all, the legend below."""

    def __init__(self, info, count, map_w=3.0):
        span = info["bounds_max"] - info["bounds_min"]
        aspect = span[1] / span[0]
        map_h = min(max(map_w * aspect, 1.5), 4.0)
        map_w = map_h / aspect if map_w * aspect != map_h else map_w
        self.columns = min(count, PANELS_PER_ROW)
        self.rows = int(math.ceil(count / float(self.columns)))
        left, gap_x, right = 0.55, 0.32, 1.05
        top, gap_y, bottom = 0.75, 0.85, 1.05
        self.width = left + self.columns * map_w + (self.columns - 1) * gap_x + right
        self.height = top + self.rows * map_h + (self.rows - 1) * gap_y + bottom
        self.map_rects = []
        for index in range(count):
            row, column = divmod(index, self.columns)
            x = left + column * (map_w + gap_x)
            y = self.height - top - (row + 1) * map_h - row * gap_y
            self.map_rects.append((x / self.width, y / self.height, map_w / self.width,
                                   map_h / self.height))
        grid_bottom = bottom / self.height
        grid_height = (self.rows * map_h + (self.rows - 1) * gap_y) / self.height
        x_bar = left + self.columns * map_w + (self.columns - 1) * gap_x + 0.18
        self.cbar_rect = (x_bar / self.width, grid_bottom, 0.13 / self.width, grid_height)
        self.legend_anchor = (0.5, 0.005)


def draw_panels(scene, panels, field_of):
    """The paper's Fig. 1 / Fig. 2 layout: one map per panel (a dict of select_panels), on one
    colour scale with one colour bar. field_of(step) -> (field, step of the file). Returns
    (figure, [map axes], colour bar)."""
    run = scene.run
    info = run.info
    layout = PanelLayout(info, len(panels))
    fig = plt.figure(figsize=(layout.width, layout.height))
    axes, filled = [], None
    for index, (panel, rect) in enumerate(zip(panels, layout.map_rects)):
        ax = fig.add_axes(rect)
        field, _ = field_of(panel["step"])
        filled = draw_map(ax, scene, panel["step"], panel["kind"], field, scale=0.75)
        ax.set_title("(%s) %s" % (chr(ord("a") + index), panel["title"]), fontsize=8.5)
        row, column = divmod(index, layout.columns)
        if column > 0:
            ax.set_ylabel("")
        axes.append(ax)
    cbar = add_colour_bar(fig, fig.add_axes(layout.cbar_rect), filled, belief_label(info),
                          info["alpha"], fontsize=8)
    fig.suptitle("%s: %s, %s robot, %s, $\\alpha$ = %g" % (
        info["scenario"], planner_label(info), info["robot"], risk_text(info), info["alpha"]),
        fontsize=10, y=1.0 - 0.12 / layout.height, va="top")
    with_plan = any(p["kind"] != "final" for p in panels)
    fig.legend(handles=scene.legend_handles(with_plan), loc="lower center",
               bbox_to_anchor=layout.legend_anchor,
               ncol=min(5 if layout.columns >= 3 else 4, 10), fontsize=7, frameon=False,
               handlelength=1.8, columnspacing=1.2, handletextpad=0.5, borderaxespad=0.2)
    return fig, axes, cbar


def draw_gp_fields(scene, step, mean, sigma):
    """μ (on the belief's colour scale) and σ of the GP after the step's sample, side by side."""
    run = scene.run
    info = run.info
    layout = PanelLayout(info, 2, map_w=3.6)
    fig = plt.figure(figsize=(layout.width + 0.9, layout.height))
    scale_x = layout.width / (layout.width + 0.9)
    ax_mean = fig.add_axes((layout.map_rects[0][0] * scale_x,) + layout.map_rects[0][1:2] +
                           (layout.map_rects[0][2] * scale_x,) + layout.map_rects[0][3:])
    mean_scene = copy.copy(scene)
    mean_scene.alpha_line = False
    filled = draw_map(ax_mean, mean_scene, step, "final", mean, scale=0.8)
    ax_mean.set_title(r"GP mean $\mu$ after step %d" % step, fontsize=9)
    cax = fig.add_axes((ax_mean.get_position().x1 + 0.1 / fig.get_figwidth(),
                        ax_mean.get_position().y0, 0.12 / fig.get_figwidth(),
                        ax_mean.get_position().height))
    add_colour_bar(fig, cax, filled, r"$\mu[\hat g]$", info["alpha"], fontsize=8)

    rect = layout.map_rects[1]
    ax_sigma = fig.add_axes((rect[0] * scale_x + 0.55 / fig.get_figwidth(), rect[1],
                             rect[2] * scale_x, rect[3]))
    sigma_scene = scene.for_field(sigma)
    filled = draw_map(ax_sigma, sigma_scene, step, "final", sigma, scale=0.8)
    ax_sigma.set_title(r"GP standard deviation $\sigma$ after step %d" % step, fontsize=9)
    ax_sigma.set_ylabel("")
    cax = fig.add_axes((ax_sigma.get_position().x1 + 0.1 / fig.get_figwidth(),
                        ax_sigma.get_position().y0, 0.12 / fig.get_figwidth(),
                        ax_sigma.get_position().height))
    cbar = fig.colorbar(filled, cax=cax)
    cbar.set_label(r"$\sigma[\hat g]$", fontsize=8)
    cbar.ax.tick_params(labelsize=7)
    fig.suptitle("%s: the GP behind the belief (%s = $\\mu$ + $c_\\beta\\sigma$), %d samples" % (
        info["scenario"], risk_text(info), int(np.count_nonzero(run.samples["step"] <= step))),
        fontsize=10, y=1.0 - 0.12 / layout.height, va="top")
    fig.legend(handles=scene.legend_handles(False, belief_line=False), loc="lower center",
               bbox_to_anchor=layout.legend_anchor, ncol=5, fontsize=7, frameon=False,
               handlelength=1.8, columnspacing=1.2, handletextpad=0.5, borderaxespad=0.2)
    return fig


def figure_metadata(fmt):
    """No timestamps or software tags: the same run gives the same bytes."""
    if fmt == "pdf":
        return {"Creator": None, "Producer": None, "CreationDate": None}
    if fmt == "svg":
        return {"Creator": None, "Date": None}
    return {"Software": None}


def save_figure(fig, stem, formats, dpi):
    """Writes stem.<fmt> for each format; returns the paths."""
    paths = []
    for fmt in formats:
        path = "%s.%s" % (stem, fmt)
        fig.savefig(path, format=fmt, dpi=dpi, metadata=figure_metadata(fmt))
        paths.append(path)
    return paths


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


def draw_summary(run, stem, formats=("png",)):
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
    paths = save_figure(fig, stem, formats, FIGURE_DPI)
    plt.close(fig)
    return paths


# ----------------------------------------------------------------------------------------
# Main
# ----------------------------------------------------------------------------------------


def parse_formats(text):
    """"png,pdf" -> ["png", "pdf"] (order kept, duplicates dropped); ValueError otherwise."""
    formats = []
    for token in text.split(","):
        token = token.strip().lower()
        if token not in FIGURE_FORMATS:
            raise ValueError("'%s' is not one of %s" % (token, ", ".join(FIGURE_FORMATS)))
        if token not in formats:
            formats.append(token)
    return formats


def parse_colour_range(values):
    """["LO", "HI"] or ["LO,HI"] -> (LO, HI) with LO < HI, finite; ValueError otherwise."""
    tokens = [t for value in values for t in value.split(",") if t.strip()]
    if len(tokens) != 2:
        raise ValueError("expected two numbers LO HI (or LO,HI), got %s" % " ".join(values))
    try:
        low, high = float(tokens[0]), float(tokens[1])
    except ValueError:
        raise ValueError("expected two numbers LO HI, got %s" % " ".join(values))
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ValueError("LO and HI must be finite")
    if not low < high:
        raise ValueError("LO (%g) must be less than HI (%g)" % (low, high))
    return low, high


def parse_args(argv):
    parser = argparse.ArgumentParser(
        prog=PROG, description="Figures and animation for a riskplan run directory "
        "(contract: docs/run_directory.md).",
        usage="%(prog)s DIR [--no-animation] [--quiet] [--max-frames N] [--format FMT[,FMT]] "
        "[--color-range LO HI] [--panels KIND=LIST]")
    parser.add_argument("directory", metavar="DIR", help="run directory")
    parser.add_argument("--no-animation", action="store_true", help="skip animation.gif")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    parser.add_argument("--max-frames", type=int, default=DEFAULT_MAX_FRAMES,
                        help="at most this many animation frames (default %(default)s)")
    parser.add_argument("--format", default="png", metavar="FMT[,FMT]",
                        help="figure file format(s): png, pdf, svg, comma-separated "
                        "(default png; the animation stays a GIF)")
    parser.add_argument("--color-range", "--colour-range", dest="color_range", nargs="+",
                        metavar="LO HI", help="one colour scale LO..HI (hazard units) for every "
                        "map, instead of the run's own range")
    parser.add_argument("--panels", metavar="KIND=LIST",
                        help="also draw figures/panels.FMT, the paper's multi-panel snapshots: "
                        "triggers=0,2,4,end (BIT*: after the K-th replanning trigger; 0 is "
                        "the initial plan), steps=K,... or times=T,... (end: the end of the run)")
    args = parser.parse_args(argv)
    if args.max_frames < 1:
        parser.error("--max-frames must be >= 1")
    try:
        args.formats = parse_formats(args.format)
    except ValueError as error:
        parser.error("--format: %s" % error)
    args.colour_range = None
    if args.color_range is not None:
        try:
            args.colour_range = parse_colour_range(args.color_range)
        except ValueError as error:
            parser.error("--color-range: %s" % error)
    args.panel_spec = None
    if args.panels is not None:
        try:
            args.panel_spec = parse_panel_spec(args.panels)
        except ValueError as error:
            parser.error("--panels: %s" % error)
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
    matplotlib.rcParams["svg.hashsalt"] = "riskplan"  # stable SVG ids: same run, same bytes
    run = Run(args.directory)
    info = run.info
    want_animation = info["animation"] and not args.no_animation
    # The frames are chosen (and their beliefs enter the colour scale) with or without the
    # animation, so the figures do not depend on --no-animation.
    frames = select_frames(run.step_list, args.max_frames)
    panels = select_panels(run, *args.panel_spec) if args.panel_spec else []
    gp_fields = run.gp_fields(run.last_step)
    say("plot_run: %s, %s, %d steps (%d..%d), %d snapshot(s)%s" %
        (info["scenario"], planner_label(info), len(run.step_list), run.first_step,
         run.last_step, len(info["snapshot_steps"]),
         (", %d animation frames" % len(frames)) if want_animation else ", no animation"))

    # First pass: read (and so validate) every belief a figure or frame uses, for one colour
    # scale over the whole run. Nothing is written before the inputs are known to be good.
    figure_steps = sorted({run.first_step, run.last_step} | set(info["snapshot_steps"]) |
                          {p["step"] for p in panels})
    low, high = math.inf, -math.inf
    for s in sorted({run.belief_step_for(s) for s in figure_steps + frames}):
        field, _ = run.belief(s)
        low, high = min(low, float(field.min())), max(high, float(field.max()))
    for s in set(figure_steps + frames):
        run.plan(s)
    scene = Scene(run, (low, high), args.colour_range)

    figures_dir = os.path.join(args.directory, "figures")
    os.makedirs(figures_dir, exist_ok=True)
    jobs = [("initial", run.first_step, "initial")]
    jobs += [("step_%04d" % s, s, "snapshot") for s in info["snapshot_steps"]]
    jobs += [("final", run.last_step, "final")]
    total = len(jobs) + 1 + (1 if panels else 0) + (1 if gp_fields else 0)
    fig = plt.figure(figsize=(scene.layout.width, scene.layout.height))
    number = 0
    for number, (name, step, kind) in enumerate(jobs, start=1):
        belief, belief_step = run.belief(step)
        draw_state(fig, scene, step, kind, belief, belief_step)
        paths = save_figure(fig, os.path.join(figures_dir, name), args.formats, FIGURE_DPI)
        say("figures: %d/%d %s" % (number, total, ", ".join(paths)))
    number += 1
    paths = draw_summary(run, os.path.join(figures_dir, "summary"), args.formats)
    say("figures: %d/%d %s" % (number, total, ", ".join(paths)))
    if panels:
        number += 1
        panel_fig, _, _ = draw_panels(scene, panels, run.belief)
        paths = save_figure(panel_fig, os.path.join(figures_dir, "panels"), args.formats,
                            FIGURE_DPI)
        plt.close(panel_fig)
        say("figures: %d/%d %s (steps %s)" % (number, total, ", ".join(paths),
                                              ", ".join(str(p["step"]) for p in panels)))
    if gp_fields:
        number += 1
        gp_fig = draw_gp_fields(scene, run.last_step, *gp_fields)
        paths = save_figure(gp_fig, os.path.join(figures_dir, "gp_fields"), args.formats,
                            FIGURE_DPI)
        plt.close(gp_fig)
        say("figures: %d/%d %s" % (number, total, ", ".join(paths)))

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
