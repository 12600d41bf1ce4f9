// Campaigns (eval/campaign.h): load a campaign file, run it to an output directory, rows and
// summaries as dicts.

#include <riskplan/eval/campaign.h>
#include <riskplan/scenario/scenario.h>

#include "common.h"

namespace riskplan_python {

using namespace riskplan;

namespace {

py::dict rowDict(const CampaignEpisodeRow& r) {
  py::dict d;
  d["episode"] = r.episode;
  d["variant"] = r.variant;
  d["planner"] = r.planner;
  d["seed"] = r.seed;
  d["num_sources"] = r.num_sources;
  d["start"] = r.start;
  d["goal"] = r.goal;
  d["start_heading_rad"] = r.start_heading_rad;
  d["goal_heading_rad"] = r.goal_heading_rad;
  d["success"] = r.success;
  d["goal_reached"] = r.goal_reached;
  d["collision_free"] = r.collision_free;
  d["exceeded_alpha"] = r.exceeded_alpha;
  d["max_true_hazard"] = r.max_true_hazard;
  d["integrated_true_hazard"] = r.integrated_true_hazard;
  d["length_above_alpha_m"] = r.length_above_alpha_m;
  d["path_length_m"] = r.path_length_m;
  d["path_length_ratio"] = r.path_length_ratio;
  d["time_to_goal_s"] = r.time_to_goal_s;
  d["min_clearance_m"] = r.min_clearance_m;
  d["final_goal_distance_m"] = r.final_goal_distance_m;
  d["max_tracking_error_m"] = r.max_tracking_error_m;
  d["steps"] = r.steps;
  d["replans"] = r.replans;
  d["failed_replans"] = r.failed_replans;
  d["triggers"] = r.triggers;
  d["num_samples"] = r.num_samples;
  d["error"] = r.error;
  d["verdict"] = r.verdict;
  d["verdict_reason"] = r.verdict_reason;
  d["plan_time_median_ms"] = r.plan_time_median_ms;
  d["plan_time_p95_ms"] = r.plan_time_p95_ms;
  d["plan_time_max_ms"] = r.plan_time_max_ms;
  d["first_plan_ms"] = r.first_plan_ms;
  d["wall_time_s"] = r.wall_time_s;
  return d;
}

py::tuple interval(const RateInterval& i) { return py::make_tuple(i.low, i.high); }

py::dict summaryDict(const VariantSummary& s) {
  py::dict d;
  d["variant"] = s.variant;
  d["planner"] = s.planner;
  d["setting"] = s.setting;
  d["episodes"] = s.episodes;
  d["errors"] = s.errors;
  d["success_rate"] = s.success_rate;
  d["goal_rate"] = s.goal_rate;
  d["infeasible_rate"] = s.infeasible_rate;
  d["time_limit_rate"] = s.time_limit_rate;
  d["collision_rate"] = s.collision_rate;
  d["exceed_alpha_rate"] = s.exceed_alpha_rate;
  d["success_interval"] = interval(s.success_interval);
  d["collision_interval"] = interval(s.collision_interval);
  d["exceed_alpha_interval"] = interval(s.exceed_alpha_interval);
  d["max_hazard_mean"] = s.max_hazard_mean;
  d["max_hazard_p95"] = s.max_hazard_p95;
  d["integrated_hazard_mean"] = s.integrated_hazard_mean;
  d["ratio_episodes"] = s.ratio_episodes;
  d["length_ratio_mean"] = s.length_ratio_mean;
  d["length_ratio_median"] = s.length_ratio_median;
  d["replans_mean"] = s.replans_mean;
  d["plan_time_median_ms"] = s.plan_time_median_ms;
  d["plan_time_p95_ms"] = s.plan_time_p95_ms;
  return d;
}

py::dict progressDict(const CampaignProgress& p) {
  py::dict d;
  d["done"] = p.done;
  d["total"] = p.total;
  d["skipped"] = p.skipped;
  d["elapsed_s"] = p.elapsed_s;
  d["eta_s"] = p.eta_s;
  d["episode"] = p.episode;
  d["variant"] = p.variant;
  return d;
}

// Runs the campaign with the GIL released; progress(dict) is called with the GIL held from
// the worker that finished a run. An exception in progress stops further calls and is
// raised after the campaign (the runs themselves are not interrupted).
py::dict runCampaignPy(const CampaignConfig& config, const std::string& out_dir, int threads,
                       std::optional<int> episodes, bool force, py::object progress) {
  if (out_dir.empty()) throw std::invalid_argument("out_dir must not be empty");
  if (threads < 0) throw std::invalid_argument("threads must be >= 0 (0: every core)");
  CampaignConfig run_config = config;
  if (episodes) {
    if (*episodes < 1) throw std::invalid_argument("episodes must be >= 1");
    run_config.episodes = *episodes;
  }
  CampaignRunOptions options;
  options.out_dir = out_dir;
  options.threads = threads;
  options.force = force;
  auto sink = std::make_shared<ErrorSink>();
  const py::object callback = progress;
  if (!callback.is_none()) {
    options.progress = [&callback, sink](const CampaignProgress& p) {
      py::gil_scoped_acquire gil;
      if (sink->failed()) return;
      try {
        callback(progressDict(p));
      } catch (py::error_already_set& e) {
        sink->capture(e);
      }
    };
  }
  UserTerms terms;
  terms.sinks.push_back(sink);
  const CampaignRunReport report =
      withoutGil(terms, [&] { return runCampaign(run_config, options); });
  py::dict d;
  d["total"] = report.total;
  d["skipped"] = report.skipped;
  d["run"] = report.run;
  d["errors"] = report.errors;
  d["threads"] = report.threads;
  d["threads_requested"] = report.threads_requested;
  d["wall_time_s"] = report.wall_time_s;
  py::list rows;
  for (const CampaignEpisodeRow& r : report.rows) rows.append(rowDict(r));
  d["rows"] = rows;
  py::list summary;
  for (const VariantSummary& s : report.summary) summary.append(summaryDict(s));
  d["summary"] = summary;
  return d;
}

}  // namespace

void bindCampaign(py::module_& m) {
  py::class_<CampaignConfig>(m, "Campaign", "A campaign file, loaded and checked (eval/campaign_config.h).")
      .def_readonly("name", &CampaignConfig::name)
      .def_readonly("description", &CampaignConfig::description)
      .def_readonly("file", &CampaignConfig::file)
      .def_readonly("base_scenario_path", &CampaignConfig::base_scenario_path)
      .def_readonly("base", &CampaignConfig::base)
      .def_readwrite("episodes", &CampaignConfig::episodes)
      .def_readonly("seed", &CampaignConfig::seed)
      .def_property_readonly("variants", [](const CampaignConfig& c) {
        std::vector<std::string> names;
        for (const CampaignVariant& v : c.variants) names.push_back(v.name);
        return names;
      })
      .def(
          "episode_scenario",
          [](const CampaignConfig& c, int episode, const std::string& variant) {
            if (episode < 0 || episode >= c.episodes) {
              throw std::invalid_argument("episode " + std::to_string(episode) + " is outside [0, " +
                                          std::to_string(c.episodes - 1) + "]");
            }
            for (std::size_t v = 0; v < c.variants.size(); ++v) {
              if (c.variants[v].name != variant) continue;
              if (c.variants[v].kind == VariantKind::kOracle) {
                throw std::invalid_argument("the oracle variant runs only inside a campaign");
              }
              Scenario s = variantScenario(c, episodeScenario(c, episode), v);
              validateScenario(s, buildWorld(s));
              return s;
            }
            throw std::invalid_argument("'" + variant + "' is not a variant of " + c.file);
          },
          py::arg("episode"), py::arg("variant"),
          "Episode i as variant v runs it, as a Scenario (`riskplan campaign --export`).");

  m.def("load_campaign", &loadCampaign, py::arg("path"),
        "Parses and checks a campaign file and its base scenario; raises ScenarioError.");
  m.def("_run_campaign", &runCampaignPy, py::arg("campaign"), py::arg("out_dir"),
        py::arg("threads"), py::arg("episodes"), py::arg("force"), py::arg("progress"));
}

}  // namespace riskplan_python
