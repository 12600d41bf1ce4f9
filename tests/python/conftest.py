"""Shared fixtures of the Python binding tests (run by ctest as python_test_*; by hand:
PYTHONPATH=build/python /usr/bin/python3 -m pytest tests/python from the repository root)."""
import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(os.environ.get("RISKPLAN_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
CLI = pathlib.Path(os.environ.get("RISKPLAN_CLI", ROOT / "build" / "apps" / "riskplan"))
SCENARIOS = ROOT / "data" / "scenarios"
BAD_SCENARIOS = ROOT / "tests" / "data" / "scenarios_bad"

# metrics.json's keys, all deterministic (wall-clock times are in timing.json).
DETERMINISTIC = None


@pytest.fixture(scope="session")
def cli():
    if not CLI.exists():
        pytest.fail(f"the riskplan CLI is not built at {CLI} (cmake --build build --target riskplan_cli)")
    return CLI


def cli_replay(cli, scenario, out_dir, *extra):
    """`riskplan replay SCENARIO --out OUT --quiet --no-plots` and its metrics.json."""
    result = subprocess.run([str(cli), "replay", str(scenario), "--out", str(out_dir), "--quiet",
                             "--no-plots", *extra], capture_output=True, text=True)
    assert result.returncode in (0, 1), result.stderr
    return json.loads((pathlib.Path(out_dir) / "metrics.json").read_text())
