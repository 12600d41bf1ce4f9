"""Campaigns: load (errors as ScenarioError), run a tiny one to an output directory, rows and
summary as dicts that agree with the files it wrote and with the episode replayed alone."""
import csv

import pytest
import riskplan

from conftest import ROOT

CAMPAIGN = """\
name: tiny
base_scenario: {base}
episodes: 3
seed: 4
start:
  position: {{min: [0.5, 0.5], max: [2.0, 9.5]}}
goal:
  position: {{min: [8.0, 0.5], max: [9.5, 9.5]}}
min_distance: 6.5
hazard:
  sources: {{min: 1, max: 1}}
  centre: {{min: [3.0, 1.5], max: [7.0, 8.5]}}
  gain: {{min: 60, max: 120}}
  width: {{min: [0.8, 0.8], max: [1.2, 1.2]}}
  phase: {{min: 0, max: 1}}
  near_line: 1.0
variants:
  - name: cvar
    planner: {{type: igpmp2}}
    risk: {{enabled: true, metric: cvar}}
  - name: unaware
    planner: {{type: igpmp2}}
    risk: {{enabled: false}}
"""


@pytest.fixture
def campaign_file(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text(CAMPAIGN.format(base=ROOT / "data" / "scenarios" / "source_on_line.yaml"))
    return path


def test_load(campaign_file):
    campaign = riskplan.load_campaign(str(campaign_file))
    assert campaign.name == "tiny" and campaign.episodes == 3
    assert campaign.variants == ["cvar", "unaware"]
    assert campaign.base.name == "source_on_line"


def test_bad_campaign_is_a_scenario_error(tmp_path, campaign_file):
    bad = tmp_path / "bad.yaml"
    bad.write_text(campaign_file.read_text().replace("episodes: 3", "episodes: 3\nepisdes: 2"))
    with pytest.raises(riskplan.ScenarioError) as caught:
        riskplan.load_campaign(str(bad))
    assert caught.value.file == str(bad) and caught.value.line == 4 and caught.value.key == "episdes"


def test_run_one_episode(tmp_path, campaign_file):
    out = tmp_path / "out"
    seen = []
    report = riskplan.run_campaign(str(campaign_file), str(out), threads=1, episodes=1,
                                   progress=seen.append)
    assert report["total"] == 2 and report["run"] == 2 and report["errors"] == 0
    assert seen[-1]["done"] == 2
    rows = report["rows"]
    assert [(r["episode"], r["variant"]) for r in rows] == [(0, "cvar"), (0, "unaware")]
    with open(out / "episodes.csv") as f:
        written = list(csv.DictReader(f))
    assert [float(r["max_true_hazard"]) for r in written] == [r["max_true_hazard"] for r in rows]
    assert [s["variant"] for s in report["summary"]] == ["cvar", "unaware"]
    assert report["summary"][0]["episodes"] == 1

    # Episode 0 as the variant "cvar" runs it, replayed alone, gives the same row values.
    scenario = riskplan.load_campaign(str(campaign_file)).episode_scenario(0, "cvar")
    alone = riskplan.run_episode(scenario).metrics
    assert alone["max_true_hazard"] == rows[0]["max_true_hazard"]
    assert alone["path_length_m"] == rows[0]["path_length_m"]

    # Resuming finds everything done; another campaign in the same directory is refused.
    again = riskplan.run_campaign(str(campaign_file), str(out), threads=1, episodes=1)
    assert again["run"] == 0 and again["skipped"] == 2
    other = tmp_path / "other.yaml"
    other.write_text(campaign_file.read_text().replace("seed: 4", "seed: 5"))
    with pytest.raises(riskplan.CampaignDirectoryError):
        riskplan.run_campaign(str(other), str(out), threads=1, episodes=1)
    with pytest.raises(ValueError):
        riskplan.run_campaign(str(campaign_file), str(out), threads=-1)
