"""The examples in examples/python run as the README says and write their figures."""
import json
import os
import subprocess
import sys

from conftest import ROOT, cli_replay

EXAMPLES = ROOT / "examples" / "python"


def run(script, *args):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, str(EXAMPLES / script), *args], capture_output=True,
                          text=True, env=env, cwd=ROOT, timeout=600)


def test_default_scenario_prints_the_clis_metrics(cli, tmp_path):
    png = tmp_path / "default.png"
    result = run("default_scenario.py", "--out", str(png))
    assert result.returncode == 0, result.stderr
    assert png.stat().st_size > 10000
    expected = cli_replay(cli, ROOT / "data" / "scenarios" / "experiment2_car.yaml", tmp_path / "cli")
    assert json.loads(result.stdout) == expected


def test_alpha_sweep_small(tmp_path):
    png = tmp_path / "sweep.png"
    result = run("alpha_sweep.py", "--alphas", "30,80", "--no-unaware", "--out", str(png))
    assert result.returncode == 0, result.stderr
    assert png.stat().st_size > 10000
    rows = [line.split() for line in result.stdout.splitlines() if line.split()[:1] in (["30"], ["80"])]
    assert len(rows) == 2
    exposure = {row[0]: float(row[1]) for row in rows}
    assert exposure["30"] <= 30 and exposure["30"] < exposure["80"]


def test_alpha_sweep_bad_input(tmp_path):
    result = run("alpha_sweep.py", "--alphas", "thirty", "--out", str(tmp_path / "x.png"))
    assert result.returncode == 2 and "--alphas" in result.stderr
    result = run("alpha_sweep.py", str(tmp_path / "missing.yaml"), "--out", str(tmp_path / "x.png"))
    assert result.returncode == 2 and "missing.yaml" in result.stderr
