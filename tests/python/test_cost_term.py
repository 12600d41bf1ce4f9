"""User cost terms written in Python: a repulsion from a point really moves the optimised path
(batch, incremental, in an episode); exceptions raised in Python come out of the call that ran
the solve, as themselves, and leave the module usable."""
import numpy as np
import pytest
import riskplan

from conftest import SCENARIOS

CENTRE = np.array([3.0, 3.0])  # on source_on_line's straight start-goal line
RADIUS = 1.0
SIGMA = 0.05


class KeepClear(riskplan.CostFunction):
    """r = max(0, R - |p - c|)/σ on one configuration q (d values)."""

    def __init__(self, d, fail_after=None):
        self.num_residuals = 1
        self.parameter_block_sizes = [d]
        self.d = d
        self.fail_after = fail_after
        self.calls = 0

    def evaluate(self, parameters, need_jacobians):
        self.calls += 1
        if self.fail_after is not None and self.calls > self.fail_after:
            raise Boom("evaluate failed on purpose")
        q = parameters[0]
        offset = q[:2] - CENTRE
        distance = float(np.hypot(*offset))
        inside = distance < RADIUS
        r = np.array([(RADIUS - distance) / SIGMA if inside else 0.0])
        if not need_jacobians:
            return r, None
        j = np.zeros((1, self.d))
        if inside and distance > 0:
            j[0, :2] = -offset / distance / SIGMA
        return r, [j]


class Boom(Exception):
    pass


class KeepClearTerm(riskplan.PointwiseCostTerm):
    def __init__(self, fail_after=None):
        super().__init__()
        self.fail_after = fail_after
        self.windows = 0

    def make_cost(self, point):
        return KeepClear(point.configuration_dim, self.fail_after)


class KeepClearStates(riskplan.CostTerm):
    """The same hinge through the general interface: every free support state."""

    def __init__(self):
        super().__init__()
        self.context = None

    def add_residuals(self, context):
        self.context = context
        for i in range(context.first_free, context.last_free + 1):
            context.add_state_cost(i, KeepClear(context.configuration_dim))


class RaisingTerm(riskplan.CostTerm):
    def add_residuals(self, context):
        raise Boom("add_residuals failed on purpose")


@pytest.fixture(scope="module")
def problem():
    scenario = riskplan.load_scenario(str(SCENARIOS / "source_on_line.yaml"))
    return scenario, scenario.world(), scenario.robot(), scenario.optimizer_settings()


def closest_approach(trajectory):
    dense = trajectory.densify(10).states[:, :2]
    return np.linalg.norm(dense - CENTRE, axis=1).min()


def solve(problem, terms):
    scenario, world, robot, settings = problem
    optimizer = riskplan.TrajectoryOptimizer(world, robot, settings, None, terms)
    initial = optimizer.initial_trajectory(scenario.start_configuration(), scenario.goal_configuration())
    return optimizer.optimize(initial)


def test_repulsion_moves_the_batch_plan(problem):
    base = solve(problem, [])
    assert base.solver["solution_usable"]
    assert closest_approach(base.trajectory) < 0.2 * RADIUS
    assert base.costs["user"] == 0.0
    kept = solve(problem, [KeepClearTerm()])
    assert kept.solver["solution_usable"] and kept.check["collision_free"]
    assert closest_approach(kept.trajectory) > 0.9 * RADIUS
    general = solve(problem, [KeepClearStates()])
    # Support states only: the states keep clear, the path between them nearly so.
    states = general.trajectory.states[:, :2]
    assert np.linalg.norm(states - CENTRE, axis=1).min() > 0.9 * RADIUS


def test_context_is_only_valid_inside_add_residuals(problem):
    term = KeepClearStates()
    solve(problem, [term])
    with pytest.raises(RuntimeError, match="only inside add_residuals"):
        term.context.num_intervals


def test_exception_in_evaluate_propagates(problem):
    with pytest.raises(Boom, match="evaluate failed on purpose"):
        solve(problem, [KeepClearTerm(fail_after=0)])
    # The module is still usable afterwards, and the next solve is clean.
    assert solve(problem, [KeepClearTerm()]).solver["solution_usable"]


def test_exception_in_add_residuals_propagates(problem):
    with pytest.raises(Boom, match="add_residuals failed on purpose"):
        solve(problem, [RaisingTerm()])


def test_bad_cost_function_is_a_value_error(problem):
    class WrongSize(KeepClear):
        def evaluate(self, parameters, need_jacobians):
            return np.zeros(3), None

    class Term(riskplan.PointwiseCostTerm):
        def make_cost(self, point):
            return WrongSize(point.configuration_dim)

    with pytest.raises(ValueError, match="residuals"):
        solve(problem, [Term()])

    class NotImplemented_(riskplan.CostTerm):
        pass

    with pytest.raises(NotImplementedError):
        solve(problem, [NotImplemented_()])


def test_incremental_planner_with_the_term(problem):
    scenario, world, robot, settings = problem
    gp = scenario.make_gp()
    risk = scenario.make_risk_cost(gp, planning=True)
    planner = riskplan.IncrementalPlanner(world, robot, settings, risk, scenario.goal_configuration(),
                                          [KeepClearTerm()])
    first = planner.start(0.0, scenario.start_configuration())
    assert first["plan_usable"] and first["plan"].shape[1] == 5
    assert closest_approach(planner.trajectory) > 0.9 * RADIUS
    t1 = planner.next_move_end_time(0.0, scenario.start_configuration())
    x1 = planner.trajectory.interpolate(t1)
    update = planner.update(t1, x1[:2], x1[2:])
    assert update["replanned"] and planner.current_index == 1
    with pytest.raises(ValueError):
        planner.update(t1 + 0.123, x1[:2], x1[2:])  # not the next support time


def test_term_in_an_episode_and_its_exception(problem):
    scenario = problem[0]
    episode = riskplan.run_episode(scenario, user_terms=[KeepClearTerm()])
    assert episode.metrics["goal_reached"] and episode.metrics["collision_free"]
    assert np.linalg.norm(episode.path - CENTRE, axis=1).min() > 0.9 * RADIUS
    baseline = riskplan.run_episode(scenario)
    assert np.linalg.norm(baseline.path - CENTRE, axis=1).min() < 0.5 * RADIUS
    with pytest.raises(Boom):
        riskplan.run_episode(scenario, user_terms=[KeepClearTerm(fail_after=5)])
    with pytest.raises(Boom):
        riskplan.run_episode(scenario, user_terms=[RaisingTerm()])
    with pytest.raises(ValueError):  # BIT* has no Ceres problem to add a term to
        riskplan.run_episode(scenario, planner="bitstar", user_terms=[KeepClearTerm()])
