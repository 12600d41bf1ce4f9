"""riskplan: risk-aware motion planning, Python bindings of the C++ library.

The API reference is docs/python.md. Arrays are numpy float64; positions are (n, 2) arrays
(a single (2,) position gives scalar results where that makes sense).
"""
import json as _json
import os as _os
import subprocess as _subprocess

from ._riskplan import (  # noqa: F401  (re-exported)
    __version__,
    Campaign,
    CampaignDirectoryError,
    CostPoint,
    CostTerm,
    CostTermContext,
    Episode,
    GaussianProcess,
    GpPrediction,
    HazardField,
    IncrementalPlanner,
    OptimizationResult,
    OptimizerSettings,
    PointwiseCostTerm,
    RiskCost,
    RiskCostValue,
    RiskMetric,
    RobotModel,
    Scenario,
    ScenarioError,
    Trajectory,
    TrajectoryOptimizer,
    World,
    load_campaign,
    load_scenario,
    standard_normal_quantile,
    straight_line_trajectory,
)
from . import _riskplan
from . import _paths

PLOT_RUN_SCRIPT = _paths.PLOT_RUN_SCRIPT
DATA_DIR = _paths.DATA_DIR


def _metrics(self):
    """metrics.json as a dict (the same keys and values `riskplan replay` writes)."""
    return _json.loads(self.metrics_json)


def _path(self):
    """(n, 2) planar positions of the executed path."""
    return self.executed_q[:, :2]


Episode.metrics = property(_metrics)
Episode.path = property(_path)


class CostFunction:
    """Base (optional) of a residual block written in Python, for CostTermContext.add_*_cost
    and PointwiseCostTerm.make_cost. Any object with these members works:

      num_residuals: int
      parameter_block_sizes: list of int (e.g. [d] for a cost on q, [2d] on x)
      evaluate(parameters, need_jacobians) -> (residuals, jacobians)
          parameters: list of 1-D float arrays (copies of the blocks)
          residuals: (num_residuals,) array
          jacobians: None when need_jacobians is False, else one (num_residuals, size)
                     array per block (d residual / d block, row-major)

    Every evaluation calls Python with the GIL held: the slow path (docs/python.md).
    """

    num_residuals = 0
    parameter_block_sizes = []

    def evaluate(self, parameters, need_jacobians):
        raise NotImplementedError


def validate(path):
    """Checks a scenario file as `riskplan validate` does; returns its size warnings (empty
    when none) and raises ScenarioError (file, line, column, key) for a bad file."""
    return load_scenario(path).warnings()


def run_episode(scenario, planner=None, risk=None, cautious=None, user_terms=(), out_dir=None,
                figures=False, progress=None):
    """Runs a scenario's closed-loop episode and returns an Episode.

    scenario: a Scenario or a path to a scenario file.
    planner: "igpmp2" | "bitstar" | "hybrid" overrides planner.type; cautious: True/False
      overrides risk.mode; risk: False plans risk-unaware (`--no-risk`), True forces it on.
    user_terms: CostTerm objects (iGPMP2 and hybrid only) added to every window.
    out_dir: also write the run directory `riskplan replay --out` writes (it must not exist
      or be empty); figures=True then draws its figures with apps/plot_run.py.
    progress: called after every step with a step dict (with out_dir: the CLI's progress
      line, a str).
    The GIL is released while the episode runs; Ctrl-C stops it between steps.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(_os.fspath(scenario))
    if planner is not None or cautious is not None:
        scenario = scenario.copy()
        if planner is not None:
            scenario.planner = planner
        if cautious is not None:
            scenario.cautious = bool(cautious)
    out = "" if out_dir is None else _os.fspath(out_dir)
    if out and _os.path.isdir(out) and _os.listdir(out):
        raise FileExistsError(f"output directory '{out}' already exists and is not empty")
    episode = _riskplan._run_episode(scenario, None if risk is None else bool(risk),
                                     list(user_terms), out, bool(out and figures), progress)
    if out and figures:
        _draw_figures(out)
    return episode


def _draw_figures(out_dir):
    figures = _os.path.join(out_dir, "figures")
    before = set(_os.listdir(figures)) if _os.path.isdir(figures) else set()
    had_animation = _os.path.exists(_os.path.join(out_dir, "animation.gif"))
    status = _subprocess.run(["/usr/bin/python3", PLOT_RUN_SCRIPT, out_dir, "--quiet"]).returncode
    drawn = ["figures/" + name for name in
             (sorted(set(_os.listdir(figures)) - before) if _os.path.isdir(figures) else [])]
    if not had_animation and _os.path.exists(_os.path.join(out_dir, "animation.gif")):
        drawn.append("animation.gif")
    _riskplan._append_to_manifest(out_dir, drawn)
    if status != 0:
        raise RuntimeError(f"plotting failed (exit status {status}): {PLOT_RUN_SCRIPT} {out_dir}")
    _riskplan._mark_run_complete(out_dir)


def run_campaign(campaign, out_dir, threads=1, episodes=None, force=False, progress=None):
    """Runs a campaign (a Campaign or a path) into out_dir like `riskplan campaign` (without
    its figures): resumes an interrupted run of the same campaign, force=True clears earlier
    results. threads: worker threads (0: every core); episodes overrides the file's count.
    Returns a dict: total, skipped, run, errors, threads, wall_time_s, rows (one dict per
    (episode, variant), sorted), summary (one dict per variant)."""
    if not isinstance(campaign, Campaign):
        campaign = load_campaign(_os.fspath(campaign))
    return _riskplan._run_campaign(campaign, _os.fspath(out_dir), int(threads), episodes,
                                   bool(force), progress)
