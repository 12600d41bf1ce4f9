"""Episodes: the same scenario and seed give the metrics `riskplan replay` writes; results come
back as numpy arrays; overrides (risk off, planner) and the run directory."""
import json

import numpy as np
import pytest
import riskplan

from conftest import SCENARIOS, cli_replay

SOURCE_ON_LINE = SCENARIOS / "source_on_line.yaml"


@pytest.fixture(scope="module")
def episode():
    return riskplan.run_episode(str(SOURCE_ON_LINE))


def test_metrics_equal_the_clis_metrics_json(cli, episode, tmp_path):
    expected = cli_replay(cli, SOURCE_ON_LINE, tmp_path / "cli")
    assert episode.metrics == expected
    assert episode.metrics_json.rstrip("\n") == (tmp_path / "cli" / "metrics.json").read_text().rstrip("\n")


def test_same_seed_same_metrics(episode):
    again = riskplan.run_episode(riskplan.load_scenario(str(SOURCE_ON_LINE)))
    assert again.metrics == episode.metrics
    np.testing.assert_array_equal(again.executed_q, episode.executed_q)


def test_arrays(episode):
    m = episode.metrics
    assert m["goal_reached"] and m["collision_free"]
    q = episode.executed_q
    assert q.dtype == np.float64 and q.ndim == 2 and q.shape[1] == 2
    assert episode.executed_t.shape == (q.shape[0],)
    assert episode.executed_qdot.shape == q.shape
    assert np.all(np.diff(episode.executed_t) >= 0)
    # The executed path is the path the metrics measured.
    length = np.sum(np.linalg.norm(np.diff(episode.path, axis=0), axis=1))
    assert length == pytest.approx(m["path_length_m"], rel=0.02)
    samples = episode.samples
    assert samples.shape == (m["num_samples"], 3)
    assert episode.sample_steps.shape == (m["num_samples"],)
    steps = episode.steps
    assert len(steps) == m["steps"] + 1  # step 0 is the first plan
    statuses = {"accepted", "repaired", "stopped", "holding", "retreating", "exploring",
                "infeasible", "goal"}
    assert {step["status"] for step in steps} <= statuses
    assert sum(step["status"] == "accepted" for step in steps[1:]) == m["accepted_steps"]
    assert {"status", "q", "update", "executing", "true_hazard"} <= set(steps[0])
    plans = episode.plans
    assert plans and plans[0][0] == 0
    assert plans[0][1].shape[1] == 1 + 2 * 2  # t, q, q_dot
    # The true hazard along the path is what the metrics report as exposure.
    hazard = riskplan.load_scenario(str(SOURCE_ON_LINE)).hazard()
    assert hazard(episode.path).max() == pytest.approx(m["max_true_hazard"], rel=0.05)


def test_risk_off_matches_cli_no_risk(cli, tmp_path):
    expected = cli_replay(cli, SOURCE_ON_LINE, tmp_path / "cli", "--no-risk")
    unaware = riskplan.run_episode(str(SOURCE_ON_LINE), risk=False)
    assert unaware.metrics == expected
    assert unaware.metrics["max_true_hazard"] > riskplan.load_scenario(str(SOURCE_ON_LINE)).alpha


def test_planner_override_runs_bitstar():
    scenario = riskplan.load_scenario(str(SCENARIOS / "experiment1_bitstar.yaml"))
    assert scenario.planner == "bitstar"
    episode = riskplan.run_episode(scenario)
    assert episode.metrics["verdict"] in ("goal", "time_limit", "infeasible", "step_limit")
    with pytest.raises(ValueError):
        riskplan.run_episode(scenario, planner="dijkstra")


def test_run_directory_like_replay(cli, tmp_path):
    out = tmp_path / "py"
    episode = riskplan.run_episode(str(SOURCE_ON_LINE), out_dir=str(out))
    expected = cli_replay(cli, SOURCE_ON_LINE, tmp_path / "cli")
    assert json.loads((out / "metrics.json").read_text()) == expected == episode.metrics
    assert (out / "executed.csv").exists() and (out / "steps.csv").exists()
    assert json.loads((out / "run.json").read_text())["status"] == "complete"
    with pytest.raises(FileExistsError):
        riskplan.run_episode(str(SOURCE_ON_LINE), out_dir=str(out))


def test_progress_callback_and_its_exception():
    seen = []
    scenario = riskplan.load_scenario(str(SOURCE_ON_LINE))
    episode = riskplan.run_episode(scenario, progress=lambda step: seen.append(step["step"]))
    assert seen == [step["step"] for step in episode.steps]

    class Stop(Exception):
        pass

    def stop(step):
        if step["step"] == 2:
            raise Stop("enough")

    with pytest.raises(Stop, match="enough"):
        riskplan.run_episode(scenario, progress=stop)


def test_runs_in_threads_release_the_gil(episode):
    """Two episodes in two Python threads at once (the GIL is released while they run) give
    the single-threaded metrics."""
    import threading

    results = [None, None]

    def run(i):
        results[i] = riskplan.run_episode(str(SOURCE_ON_LINE)).metrics

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == [episode.metrics, episode.metrics]


def test_ctrl_c_stops_an_episode(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    script = tmp_path / "interrupted.py"
    script.write_text(
        "import signal, sys, riskplan\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "print('started', flush=True)\n"
        "try:\n"
        f"    riskplan.run_episode({str(SCENARIOS / 'experiment2_car.yaml')!r})\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
        "    sys.exit(42)\n"
        "print('finished', flush=True)\n")
    child = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "started"
    time.sleep(0.5)  # inside the episode (it takes seconds; earlier, the load raises it too)
    child.send_signal(signal.SIGINT)
    out, _ = child.communicate(timeout=120)
    assert child.returncode == 42 and out.strip() == "interrupted"
