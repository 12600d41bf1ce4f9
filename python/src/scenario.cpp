// Scenario files (load, validate, edit, write), the episode runner and its results.

#include <riskplan/scenario/scenario.h>
#include <riskplan/scenario/scenario_runner.h>
#include <riskplan/sim/episode.h>
#include <riskplan/sim/run_output.h>

#include "common.h"

namespace riskplan_python {

using namespace riskplan;

namespace {

// An episode's result and what its arrays need.
struct Episode {
  EpisodeResult result;
  std::string metrics_json;
};

PlannerKind parsePlanner(const std::string& name) {
  if (name == "igpmp2") return PlannerKind::kIgpmp2;
  if (name == "bitstar") return PlannerKind::kBitStar;
  if (name == "hybrid") return PlannerKind::kHybrid;
  throw std::invalid_argument("planner must be igpmp2, bitstar or hybrid, not '" + name + "'");
}

// The CLI's checks before a run: values (for a scenario edited in Python), start and goal.
void checkForRun(const Scenario& scenario) {
  checkScenarioValues(scenario);
  validateScenario(scenario, buildWorld(scenario));
}

py::dict stepDict(const StepRecord& r) {
  py::dict d;
  d["step"] = r.step;
  d["t"] = r.state.t;
  d["q"] = r.state.q;
  d["q_dot"] = r.state.q_dot;
  d["status"] = std::string(toString(r.status));
  d["rejected_by"] = r.rejected_by == PlanTest::kNone ? std::string() : std::string(toString(r.rejected_by));
  d["rejection"] = r.rejection;
  d["executed_plan_risk"] = r.executed_plan_risk;
  d["num_samples"] = r.num_samples;
  d["true_hazard"] = r.true_hazard;
  d["max_plan_risk"] = r.max_plan_risk;
  d["tracking_error_m"] = r.tracking_error_m;
  d["update"] = planUpdateDict(r.update);
  d["executing"] = referenceArray(r.executing);
  return d;
}

py::array_t<double> statesArray(const std::vector<RobotState>& states, int part) {
  // part 0: t (n,), 1: q (n, d), 2: q_dot (n, d)
  const py::ssize_t n = static_cast<py::ssize_t>(states.size());
  const py::ssize_t d = states.empty() ? 0 : states.front().q.size();
  if (part == 0) {
    py::array_t<double> out(n);
    auto a = out.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) a(i) = states[i].t;
    return out;
  }
  py::array_t<double> out({n, d});
  auto a = out.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const Eigen::VectorXd& v = part == 1 ? states[i].q : states[i].q_dot;
    for (py::ssize_t j = 0; j < d; ++j) a(i, j) = v(j);
  }
  return out;
}

// Runs a scenario's episode (with the run directory when out_dir is not empty), GIL released.
// progress(step dict) is called after every step with the GIL held; Ctrl-C stops the run
// between steps (KeyboardInterrupt).
Episode runEpisode(const Scenario& scenario, std::optional<bool> risk_enabled,
                   const std::vector<std::shared_ptr<CostTerm>>& user_terms,
                   const std::string& out_dir, bool figures_to_follow, py::object progress) {
  checkForRun(scenario);
  UserTerms terms = userTerms(user_terms);
  auto progress_sink = std::make_shared<ErrorSink>();
  terms.sinks.push_back(progress_sink);
  ScenarioOverrides overrides;
  overrides.risk_enabled = risk_enabled;
  overrides.user_terms = terms.terms;
  // Holds the callable, released with the GIL held (the caller's frame).
  const py::object callback = progress;
  auto onStep = [&callback, &progress_sink](const StepRecord& record) {
    py::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!callback.is_none()) callback(stepDict(record));
    } catch (py::error_already_set& e) {
      progress_sink->capture(e);
      throw PythonError("the progress callback raised an exception or the run was interrupted");
    }
  };
  Episode episode;
  episode.result = withoutGil(terms, [&] {
    if (out_dir.empty()) return runScenario(scenario, overrides, onStep);
    // replayScenario reports progress as the CLI's lines; the step hook is the same loop.
    ReplayOptions options;
    options.out_dir = out_dir;
    options.overrides = overrides;
    options.figures_to_follow = figures_to_follow;
    options.progress = [&callback, &progress_sink](const std::string& line) {
      py::gil_scoped_acquire gil;
      try {
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        if (!callback.is_none()) callback(line);
      } catch (py::error_already_set& e) {
        progress_sink->capture(e);
        throw PythonError("the progress callback raised an exception or the run was interrupted");
      }
    };
    return replayScenario(scenario, options);
  });
  episode.metrics_json = metricsToJson(episode.result.metrics);
  return episode;
}

}  // namespace

void bindScenario(py::module_& m) {
  py::class_<Scenario>(m, "Scenario",
                       "A scenario file's contents (scenario/scenario.h). Properties can be "
                       "edited; run_episode checks the values again before running.")
      .def("copy", [](const Scenario& s) { return Scenario(s); })
      .def("__copy__", [](const Scenario& s) { return Scenario(s); })
      .def("__deepcopy__", [](const Scenario& s, py::dict) { return Scenario(s); }, py::arg("memo"))
      .def_readwrite("name", &Scenario::name)
      .def_readwrite("description", &Scenario::description)
      .def_readwrite("seed", &Scenario::seed)
      .def_readonly("file", &Scenario::file)
      .def_property("planner", [](const Scenario& s) { return std::string(toString(s.planner.type)); },
                    [](Scenario& s, const std::string& name) { s.planner.type = parsePlanner(name); })
      .def_property("cautious", [](const Scenario& s) { return s.risk.cautious; },
                    [](Scenario& s, bool on) { s.risk.cautious = on; })
      .def_property("risk_enabled", [](const Scenario& s) { return s.risk.enabled; },
                    [](Scenario& s, bool on) { s.risk.enabled = on; })
      .def_property("alpha", [](const Scenario& s) { return s.risk.cost.alpha; },
                    [](Scenario& s, double a) { s.risk.cost.alpha = a; })
      .def_property("forecast_bias_window", [](const Scenario& s) { return s.risk.forecast_bias_window; },
                    [](Scenario& s, int n) { s.risk.forecast_bias_window = n; }, "risk.forecast_bias_window")
      .def_property("growth_forecast_floor", [](const Scenario& s) { return s.risk.growth_forecast_floor; },
                    [](Scenario& s, double f) { s.risk.growth_forecast_floor = f; },
                    "risk.growth_forecast_floor (fraction of alpha; 0 = the linear forecast)")
      .def_property("stop_evidence", [](const Scenario& s) { return s.risk.stop_evidence; },
                    [](Scenario& s, double k) { s.risk.stop_evidence = k; },
                    "risk.stop_evidence (fraction of s_f the stopping point's sigma may reach; 0 = off)")
      .def_property("alpha_plan", [](const Scenario& s) { return s.risk.alpha_plan; },
                    [](Scenario& s, std::optional<double> a) { s.risk.alpha_plan = a; },
                    "risk.alpha_plan as written (None: derived, see effective_alpha_plan())")
      .def_property("beta", [](const Scenario& s) { return s.risk.cost.beta; },
                    [](Scenario& s, double b) { s.risk.cost.beta = b; })
      .def_property("gamma", [](const Scenario& s) { return s.risk.cost.gamma; },
                    [](Scenario& s, double g) { s.risk.cost.gamma = g; })
      .def_property("metric", [](const Scenario& s) { return toString(s.risk.cost.metric); },
                    [](Scenario& s, const std::string& name) { s.risk.cost.metric = parseRiskMetricKind(name); })
      .def_property("risk_sigma", [](const Scenario& s) { return s.risk.sigma; },
                    [](Scenario& s, double v) { s.risk.sigma = v; })
      .def_readwrite("duration_s", &Scenario::duration_s)
      .def_readwrite("mission_time_limit_s", &Scenario::mission_time_limit_s)
      .def_readwrite("goal_tolerance", &Scenario::goal_tolerance)
      .def_property("start", [](const Scenario& s) { return s.start.position; },
                    [](Scenario& s, const Eigen::Vector2d& p) { s.start.position = p; })
      .def_property("start_heading", [](const Scenario& s) { return s.start.heading_rad; },
                    [](Scenario& s, double h) { s.start.heading_rad = h; })
      .def_property("goal", [](const Scenario& s) { return s.goal.position; },
                    [](Scenario& s, const Eigen::Vector2d& p) { s.goal.position = p; })
      .def_property("goal_heading", [](const Scenario& s) { return s.goal.heading_rad; },
                    [](Scenario& s, double h) { s.goal.heading_rad = h; })
      .def_property_readonly("robot_type", [](const Scenario& s) { return toString(s.robot.type); })
      .def_property("sensor_noise_variance", [](const Scenario& s) { return s.sensor.noise_variance; },
                    [](Scenario& s, double v) { s.sensor.noise_variance = v; })
      .def_property("gp_hyperparameters",
                    [](const Scenario& s) {
                      py::dict d;
                      d["signal_variance"] = s.gp.hyperparameters.signal_variance;
                      d["length_scale"] = s.gp.hyperparameters.length_scale;
                      d["noise_variance"] = s.gp.hyperparameters.noise_variance;
                      return d;
                    },
                    [](Scenario& s, const py::dict& d) {
                      for (auto item : d) {
                        const std::string key = py::cast<std::string>(item.first);
                        const double value = py::cast<double>(item.second);
                        if (key == "signal_variance") s.gp.hyperparameters.signal_variance = value;
                        else if (key == "length_scale") s.gp.hyperparameters.length_scale = value;
                        else if (key == "noise_variance") s.gp.hyperparameters.noise_variance = value;
                        else throw std::invalid_argument("unknown GP hyperparameter '" + key + "'");
                      }
                    })
      .def_property("gp_fit_period", [](const Scenario& s) { return s.gp.fit_period; },
                    [](Scenario& s, int k) { s.gp.fit_period = k; })
      .def_property("intervals", [](const Scenario& s) { return s.planner.igpmp2.intervals; },
                    [](Scenario& s, int n) { s.planner.igpmp2.intervals = n; }, "planner.igpmp2.intervals")
      .def_property("max_iterations", [](const Scenario& s) { return s.planner.igpmp2.max_iterations; },
                    [](Scenario& s, int n) { s.planner.igpmp2.max_iterations = n; },
                    "planner.igpmp2.max_iterations")
      .def_property("replan_budget_s", [](const Scenario& s) { return s.planner.igpmp2.replan_budget_s; },
                    [](Scenario& s, std::optional<double> v) { s.planner.igpmp2.replan_budget_s = v; },
                    "planner.igpmp2.replan_budget_s (None: unbounded, reproducible)")
      .def_property("bitstar_budget_s", [](const Scenario& s) { return s.planner.bitstar.budget_s; },
                    [](Scenario& s, double v) { s.planner.bitstar.budget_s = v; })
      .def_property("bitstar_max_iterations", [](const Scenario& s) { return s.planner.bitstar.max_iterations; },
                    [](Scenario& s, int n) { s.planner.bitstar.max_iterations = n; })
      .def_property("animation", [](const Scenario& s) { return s.outputs.animation; },
                    [](Scenario& s, bool on) { s.outputs.animation = on; })
      .def_property("snapshot_count", [](const Scenario& s) { return s.outputs.snapshot_count; },
                    [](Scenario& s, int n) { s.outputs.snapshot_count = n; })
      .def_property_readonly("expect_max_hazard", [](const Scenario& s) { return s.expect.max_hazard; })
      .def("check", &checkForRun,
           "Value checks (checkScenarioValues) and start/goal checks (validateScenario); raises "
           "ScenarioError.")
      .def("warnings", &scenarioWarnings, "The size warnings `riskplan validate` prints.")
      .def("explanation", &scenarioExplanation, "What `riskplan validate --explain` prints.")
      .def("yaml", [](const Scenario& s, const std::string& header) { return scenarioYaml(s, header); },
           py::arg("header") = "", "The scenario as a scenario file that loads to the same run.")
      .def("world", [](const Scenario& s) { return std::make_shared<World>(buildWorld(s)); })
      .def("robot", &buildRobot)
      .def("hazard", [](const Scenario& s) { return HazardField(s.hazard_sources, s.hazard_prior_sample); },
           "The true hazard field g.")
      .def("start_configuration", [](const Scenario& s) { return toConfiguration(s.start, s.robot.type); })
      .def("goal_configuration", [](const Scenario& s) { return toConfiguration(s.goal, s.robot.type); })
      .def("prior_risk", &priorRisk)
      .def("effective_alpha_plan", &alphaPlan)
      .def("optimizer_settings",
           [](const Scenario& s) { return optimizerSettings(s, s.robot.type == RobotType::kPoint ? 2 : 3); },
           "The scenario's iGPMP2 settings as OptimizerSettings.")
      .def("make_gp", [](const Scenario& s) { return std::make_shared<GaussianProcess>(s.gp.hyperparameters); },
           "An empty GP with the scenario's hyperparameters.")
      .def("make_risk_cost",
           [](const Scenario& s, std::shared_ptr<GaussianProcess> gp, bool planning) {
             if (!gp) throw std::invalid_argument("gp must be a GaussianProcess, not None");
             RiskCostParameters p = s.risk.cost;
             if (planning) p.alpha = alphaPlan(s);
             return std::make_shared<RiskCost>(gp, p);
           },
           py::arg("gp"), py::arg("planning") = false,
           "The scenario's risk cost on gp (planning=True: its knee at effective_alpha_plan()).")
      .def("__repr__", [](const Scenario& s) {
        return "<riskplan.Scenario '" + s.name + "' " + toString(s.planner.type) + ", " +
               toString(s.robot.type) + " robot>";
      });

  m.def(
      "load_scenario",
      [](const std::string& path, bool validate) {
        Scenario s = loadScenario(path);
        if (validate) validateScenario(s, buildWorld(s));
        return s;
      },
      py::arg("path"), py::arg("validate") = true,
      "Parses and checks a scenario file (and, with validate, that start and goal are clear), "
      "as `riskplan replay` does. Raises ScenarioError (file, line, column, key attributes).");

  py::class_<Episode>(m, "Episode", "One closed-loop episode's result (sim/episode.h).")
      .def_readonly("metrics_json", &Episode::metrics_json,
                    "metrics.json's text: the same bytes `riskplan replay` writes")
      .def_property_readonly("executed_t", [](const Episode& e) { return statesArray(e.result.executed, 0); })
      .def_property_readonly("executed_q", [](const Episode& e) { return statesArray(e.result.executed, 1); })
      .def_property_readonly("executed_qdot", [](const Episode& e) { return statesArray(e.result.executed, 2); })
      .def_property_readonly("samples", [](const Episode& e) {
        py::array_t<double> out({static_cast<py::ssize_t>(e.result.samples.size()), py::ssize_t{3}});
        auto a = out.mutable_unchecked<2>();
        for (std::size_t i = 0; i < e.result.samples.size(); ++i) {
          a(i, 0) = e.result.samples[i].position.x();
          a(i, 1) = e.result.samples[i].position.y();
          a(i, 2) = e.result.samples[i].value;
        }
        return out;
      }, "(n, 3) array of GP samples: x, y, noisy reading z")
      .def_property_readonly("sample_steps", [](const Episode& e) {
        std::vector<int> steps;
        for (const HazardSample& s : e.result.samples) steps.push_back(s.step);
        return py::array_t<int>(steps.size(), steps.data());
      })
      .def_property_readonly("steps", [](const Episode& e) {
        py::list out;
        for (const StepRecord& r : e.result.steps) out.append(stepDict(r));
        return out;
      }, "One dict per step (status, state, the planner's update with its plan, ...)")
      .def_property_readonly("plans", [](const Episode& e) {
        py::list out;
        for (const StepRecord& r : e.result.steps) {
          if (!r.update.replanned || r.update.plan.empty()) continue;
          out.append(py::make_tuple(r.step, referenceArray(r.update.plan)));
        }
        return out;
      }, "(step, plan array) for every step whose planner computed a plan")
      .def_property_readonly("timing", [](const Episode& e) {
        const EpisodeMetrics& mt = e.result.metrics;
        py::dict d;
        d["planning_time_median_ms"] = mt.planning_time_median_ms;
        d["planning_time_p95_ms"] = mt.planning_time_p95_ms;
        d["planning_time_max_ms"] = mt.planning_time_max_ms;
        d["global_search_median_ms"] = mt.global_search_median_ms;
        d["global_search_p95_ms"] = mt.global_search_p95_ms;
        d["global_search_max_ms"] = mt.global_search_max_ms;
        return d;
      }, "Wall-clock times (not deterministic; timing.json's values)");

  m.def("_run_episode", &runEpisode, py::arg("scenario"), py::arg("risk_enabled"),
        py::arg("user_terms"), py::arg("out_dir"), py::arg("figures_to_follow"),
        py::arg("progress"));
  m.def("_mark_run_complete", &markRunComplete, py::arg("out_dir"));
  m.def("_append_to_manifest", &appendToManifest, py::arg("out_dir"), py::arg("relative_paths"));
}

}  // namespace riskplan_python
