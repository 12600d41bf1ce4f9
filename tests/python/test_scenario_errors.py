"""Scenario files: a bad file raises riskplan.ScenarioError carrying the file, line, column and
key the CLI reports, with the CLI's own message."""
import subprocess

import pytest
import riskplan

from conftest import BAD_SCENARIOS, SCENARIOS


def expectation(path):
    """The corpus's first line: `# expect: <line> <key or -> <fragment of the message>`."""
    first = path.read_bytes().decode("utf-8", "replace").splitlines()[0] if path.stat().st_size else ""
    assert first.startswith("# expect: "), f"{path}: no expectation line"
    line, key, *fragment = first[len("# expect: "):].split(" ", 2)
    return int(line), "" if key == "-" else key, fragment[0] if fragment else ""


BAD = sorted(BAD_SCENARIOS.glob("*.yaml"))


def test_corpus_is_there():
    assert len(BAD) > 50


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_bad_scenario_raises_with_file_line_key(path):
    line, key, fragment = expectation(path)
    with pytest.raises(riskplan.ScenarioError) as caught:
        riskplan.load_scenario(str(path))
    error = caught.value
    assert error.file == str(path)
    assert error.line == line
    assert error.column > 0
    assert error.key == key
    assert fragment in error.detail
    assert str(error).startswith(f"{path}:{line}:{error.column}: " + (f"{key}: " if key else ""))
    assert isinstance(error, ValueError)


@pytest.mark.parametrize("name", ["unknown_nested_key", "duplicate_key", "empty_file",
                                  "goal_outside_world", "unknown_top_level_key"])
def test_message_is_the_clis(cli, name):
    path = BAD_SCENARIOS / f"{name}.yaml"
    result = subprocess.run([str(cli), "validate", str(path)], capture_output=True, text=True)
    assert result.returncode == 2
    with pytest.raises(riskplan.ScenarioError) as caught:
        riskplan.validate(str(path))
    assert str(caught.value) == result.stderr.strip()


def test_unknown_key_names_the_key_and_suggests():
    path = BAD_SCENARIOS / "unknown_nested_key.yaml"
    with pytest.raises(riskplan.ScenarioError) as caught:
        riskplan.load_scenario(str(path))
    assert (caught.value.line, caught.value.column, caught.value.key) == (7, 3, "risk.bta")
    assert "did you mean 'beta'?" in str(caught.value)


def test_missing_file_is_a_scenario_error(tmp_path):
    with pytest.raises(riskplan.ScenarioError) as caught:
        riskplan.load_scenario(str(tmp_path / "nope.yaml"))
    assert caught.value.file == str(tmp_path / "nope.yaml")


def test_shipped_scenarios_load_and_validate():
    for path in sorted(SCENARIOS.glob("*.yaml")):
        scenario = riskplan.load_scenario(str(path))
        assert scenario.file == str(path)
        assert isinstance(riskplan.validate(str(path)), list)


def test_edited_values_are_checked_before_a_run():
    scenario = riskplan.load_scenario(str(SCENARIOS / "source_on_line.yaml"))
    scenario.beta = 1.5
    with pytest.raises(riskplan.ScenarioError) as caught:
        scenario.check()
    assert caught.value.key == "risk.beta"
    with pytest.raises(riskplan.ScenarioError):
        riskplan.run_episode(scenario)
    with pytest.raises(ValueError):
        scenario.planner = "astar"


def test_yaml_round_trip(tmp_path):
    scenario = riskplan.load_scenario(str(SCENARIOS / "experiment2_car.yaml"))
    copy = tmp_path / "copy.yaml"
    copy.write_text(scenario.yaml("a copy"))
    again = riskplan.load_scenario(str(copy))
    assert again.yaml() == scenario.yaml()
