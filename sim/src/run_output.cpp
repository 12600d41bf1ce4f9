#include "riskplan/sim/run_output.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "riskplan/core/format.h"
#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_metric.h"
#include "riskplan/sim/interrupt.h"

namespace riskplan {

namespace fs = std::filesystem;

namespace {

std::string stepName(const char* prefix, int step) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%s_step_%04d.csv", prefix, step);
  return buffer;
}

// A file written under a temporary name and renamed into place by commit(), so an
// interrupted run never leaves a cut file under the final name; abandoned, the temporary is
// removed. Each name is listed in the manifest before the file appears, so that --force can
// later remove exactly what riskplan wrote.
class AtomicFile {
 public:
  AtomicFile(const fs::path& root, const std::string& relative)
      : path_(root / relative), temporary_(path_.string() + ".tmp") {
    appendToManifest(root.string(), {relative});
    setPendingFile(temporary_.string());
    out_.open(temporary_, std::ios::binary | std::ios::trunc);
    if (!out_) throw std::runtime_error("cannot write " + temporary_.string());
    out_.precision(9);
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() {
    if (!committed_) {
      setPendingFile("");
      out_.close();
      std::error_code ignored;
      fs::remove(temporary_, ignored);
    }
  }
  std::ostream& stream() { return out_; }
  void commit() {
    out_.flush();
    if (!out_) throw std::runtime_error("cannot write " + temporary_.string());
    out_.close();
    std::error_code error;
    fs::rename(temporary_, path_, error);
    setPendingFile("");
    if (error) throw std::runtime_error("cannot replace " + path_.string() + ": " + error.message());
    committed_ = true;
  }

 private:
  fs::path path_;
  fs::path temporary_;
  std::ofstream out_;
  bool committed_ = false;
};

void writeText(const fs::path& root, const std::string& relative, const std::string& text) {
  AtomicFile file(root, relative);
  file.stream() << text;
  file.commit();
}

// 9 significant digits keep the CSVs exact enough to replot, and identical text for identical
// doubles.
std::string number(double v) { return formatSignificant(v, 9); }

// The GP mean and σ grids of every step are rounded to 1e-4 hazard units, far below any
// sensor noise, so that cells far from the data (μ ~ 1e-12) print as "0" and fields/ stays
// near twice, not three times, the size of the belief grids alone.
constexpr double kGpFieldResolution = 1e-4;  // hazard units
std::string gpFieldNumber(double v) {
  const double rounded = std::round(v / kGpFieldResolution) * kGpFieldResolution;
  return number(rounded == 0.0 ? 0.0 : rounded);  // no "-0"
}

// A GP field file (μ or σ): the values row by row (row j is y = y0 + j·dx), nx to a line.
void writeGpGrid(const fs::path& root, const std::string& relative,
                 const std::vector<float>& values, int nx) {
  AtomicFile file(root, relative);
  std::ostream& out = file.stream();
  for (std::size_t k = 0; k < values.size(); ++k) {
    out << gpFieldNumber(values[k]) << ((k + 1) % static_cast<std::size_t>(nx) == 0 ? "\n" : ",");
  }
  file.commit();
}

nlohmann::json vectorJson(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

double theta(const Eigen::VectorXd& q) { return q.size() >= 3 ? q[2] : 0.0; }

}  // namespace

const char* const kManifestFile = "riskplan_manifest.txt";

void appendToManifest(const std::string& out_dir, const std::vector<std::string>& relative_paths) {
  const fs::path path = fs::path(out_dir) / kManifestFile;
  const bool fresh = !fs::exists(path);
  std::ofstream out(path, std::ios::app);
  if (fresh) out << "# files riskplan wrote in this directory; --force removes these and no others\n";
  for (const std::string& relative : relative_paths) out << relative << "\n";
  out.flush();
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::vector<std::string> readManifest(const std::string& out_dir) {
  std::vector<std::string> paths;
  std::ifstream in(fs::path(out_dir) / kManifestFile);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const fs::path relative(line);
    // Only plain relative paths inside the directory: a manifest edited by hand (or by
    // someone else) must not make --force delete anything outside it.
    bool inside = relative.is_relative();
    for (const fs::path& part : relative) inside = inside && part != ".." && part != ".";
    if (inside) paths.push_back(line);
  }
  return paths;
}

void markRunComplete(const std::string& out_dir) {
  const fs::path root(out_dir);
  std::ifstream in(root / "run.json");
  nlohmann::ordered_json run = nlohmann::ordered_json::parse(in);
  run["status"] = "complete";
  writeText(root, "run.json", run.dump(2) + "\n");
}

std::string metricsToJson(const EpisodeMetrics& m, int indent) {
  nlohmann::ordered_json j;
  j["goal_reached"] = m.goal_reached;
  j["collision_free"] = m.collision_free;
  j["min_clearance_m"] = m.min_clearance_m;
  j["max_true_hazard"] = m.max_true_hazard;
  j["integrated_true_hazard"] = m.integrated_true_hazard;
  j["length_above_alpha_m"] = m.length_above_alpha_m;
  j["path_length_m"] = m.path_length_m;
  j["time_to_goal_s"] = m.time_to_goal_s;
  j["final_goal_distance_m"] = m.final_goal_distance_m;
  j["steps"] = m.steps;
  j["replans"] = m.replans;
  j["failed_replans"] = m.failed_replans;
  j["interrupts"] = m.interrupts;
  j["verdict"] = m.verdict;
  j["verdict_reason"] = m.verdict_reason;
  j["accepted_steps"] = m.accepted;
  j["repaired_steps"] = m.repaired;
  j["stopped_steps"] = m.stopped;
  j["holding_steps"] = m.holding;
  j["retreating_steps"] = m.retreating;
  j["exploring_steps"] = m.exploring;
  j["max_executed_plan_risk"] = m.max_executed_plan_risk;
  j["triggers"] = m.triggers;
  j["global_searches"] = m.global_searches;
  j["max_tracking_error_m"] = m.max_tracking_error_m;
  j["num_samples"] = m.num_samples;
  return j.dump(indent);
}

RunRecorder::RunRecorder(std::string out_dir, RunDescription description, const World& world,
                         const HazardField& hazard)
    : out_dir_(std::move(out_dir)), description_(std::move(description)), hazard_(hazard) {
  if (!(description_.field_resolution > 0.0)) {
    throw std::invalid_argument("RunRecorder: field_resolution must be positive");
  }
  const fs::path root(out_dir_);
  fs::create_directories(root / "fields");
  fs::create_directories(root / "plans");
  // Until finish() says otherwise, the directory holds an unfinished run.
  writeText(root, "run.json", nlohmann::ordered_json{{"status", "running"}}.dump(2) + "\n");

  const WorldBounds& b = description_.bounds;
  const double dx = description_.field_resolution;
  nx_ = std::max(2, static_cast<int>(std::floor((b.max.x() - b.min.x()) / dx)) + 1);
  ny_ = std::max(2, static_cast<int>(std::floor((b.max.y() - b.min.y()) / dx)) + 1);
  grid_origin_ = b.min;
  {
    nlohmann::ordered_json grid{{"x0", grid_origin_.x()}, {"y0", grid_origin_.y()}, {"dx", dx},
                                {"nx", nx_}, {"ny", ny_}};
    writeText(root, "fields/grid.json", grid.dump(2) + "\n");
  }
  AtomicFile hazard_file(root, "fields/true_hazard.csv");
  AtomicFile sdf_file(root, "fields/sdf.csv");
  std::ostream& hazard_out = hazard_file.stream();
  std::ostream& sdf_out = sdf_file.stream();
  for (int j = 0; j < ny_; ++j) {
    for (int i = 0; i < nx_; ++i) {
      const Eigen::Vector2d p = grid_origin_ + dx * Eigen::Vector2d(i, j);
      const char* sep = i + 1 < nx_ ? "," : "\n";
      hazard_out << number(hazard.value(p)) << sep;
      sdf_out << number(world.sdf.distance(p)) << sep;
    }
  }
  hazard_file.commit();
  sdf_file.commit();
}

void RunRecorder::recordStep(const StepRecord& record, const RiskCost& belief) {
  const fs::path root(out_dir_);
  {
    // One posterior per cell gives all three grids: r_β = μ + c_β σ exactly as belief.risk(p)
    // computes it (so the belief file is unchanged), and μ and σ beside it. The belief is
    // streamed; μ and σ are kept (as float: they are written to 1e-4, and a grid at the size
    // limit then takes 200 MB, not 600) and written after it, so that at most one temporary
    // file is pending at a time (the interrupt handler removes that one).
    const GaussianProcess& gp = *belief.gpHandle();
    const RiskMetric& metric = belief.metric();
    const double dx = description_.field_resolution;
    const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
    std::vector<float> mean(cells), sigma(cells);
    {
      AtomicFile file(root, "fields/" + stepName("belief", record.step));
      std::ostream& out = file.stream();
      for (int j = 0; j < ny_; ++j) {
        for (int i = 0; i < nx_; ++i) {
          const Eigen::Vector2d p = grid_origin_ + dx * Eigen::Vector2d(i, j);
          const GpPrediction prediction = gp.predict(p, false);
          const std::size_t k = static_cast<std::size_t>(j) * nx_ + i;
          mean[k] = static_cast<float>(prediction.mean);
          sigma[k] = static_cast<float>(prediction.stddev);
          out << number(metric.value(prediction.mean, prediction.stddev))
              << (i + 1 < nx_ ? "," : "\n");
        }
      }
      file.commit();
    }
    writeGpGrid(root, "fields/" + stepName("mean", record.step), mean, nx_);
    writeGpGrid(root, "fields/" + stepName("sigma", record.step), sigma, nx_);
  }
  if (record.step == 0 || record.update.replanned) {
    // What the robot follows after this step (the supervisor's choice), not the proposal.
    AtomicFile file(root, "plans/" + stepName("plan", record.step));
    std::ostream& out = file.stream();
    out << "x,y,theta\n";
    for (const ReferenceSample& s : record.executing) {
      if (s.t + 1e-9 < record.state.t) continue;  // only what lies ahead of the robot
      out << number(s.q[0]) << "," << number(s.q[1]) << "," << number(theta(s.q)) << "\n";
    }
    file.commit();
  }
}

void RunRecorder::finish(const EpisodeResult& result) const {
  const fs::path root(out_dir_);
  {
    AtomicFile file(root, "executed.csv");
    std::ostream& out = file.stream();
    out << "step,t,x,y,theta,true_hazard\n";
    // Map each executed state to the step it leads to: states after step k's time belong to
    // step k + 1.
    std::size_t next_step = 0;
    const auto& steps = result.steps;
    for (const RobotState& s : result.executed) {
      while (next_step + 1 < steps.size() && s.t > steps[next_step].state.t + 1e-9) ++next_step;
      const int step = steps.empty() ? 0 : steps[next_step].step;
      out << step << "," << number(s.t) << "," << number(s.q[0]) << "," << number(s.q[1]) << ","
          << number(theta(s.q)) << "," << number(hazard_.value(s.q.head<2>())) << "\n";
    }
    file.commit();
  }
  {
    AtomicFile file(root, "samples.csv");
    std::ostream& out = file.stream();
    out << "step,x,y,z\n";
    for (const HazardSample& s : result.samples) {
      out << s.step << "," << number(s.position.x()) << "," << number(s.position.y()) << ","
          << number(s.value) << "\n";
    }
    file.commit();
  }
  {
    AtomicFile file(root, "triggers.csv");
    std::ostream& out = file.stream();
    out << "step,x,y\n";
    for (const StepRecord& r : result.steps) {
      if (!r.update.replan_trigger) continue;
      out << r.step << "," << number(r.update.replan_trigger->x()) << ","
          << number(r.update.replan_trigger->y()) << "\n";
    }
    file.commit();
  }
  nlohmann::ordered_json timing;
  timing["note"] = "wall-clock times; not deterministic, hence not in metrics.json";
  timing["planning_time_median_ms"] = result.metrics.planning_time_median_ms;
  timing["planning_time_p95_ms"] = result.metrics.planning_time_p95_ms;
  timing["planning_time_max_ms"] = result.metrics.planning_time_max_ms;
  timing["global_search_median_ms"] = result.metrics.global_search_median_ms;
  timing["global_search_p95_ms"] = result.metrics.global_search_p95_ms;
  timing["global_search_max_ms"] = result.metrics.global_search_max_ms;
  nlohmann::json per_step = nlohmann::json::array();
  {
    AtomicFile file(root, "steps.csv");
    std::ostream& out = file.stream();
    out << "step,t,planning_time_ms,max_plan_risk,num_samples,replanned,solver_iterations,"
           "tracking_error_m,plan_usable,status,rejected_by,executed_plan_risk,global_search,"
           "global_search_ms,candidates,candidates_passed,winner,certified_area_m2,"
           "frontier,frontier_x,frontier_y,triggered,trigger_count,interrupted\n";
    int trigger_count = 0;  // BIT*'s event triggers so far, this step's included
    for (const StepRecord& r : result.steps) {
      if (r.update.replan_trigger) ++trigger_count;
      out << r.step << "," << number(r.state.t) << "," << number(1e3 * r.update.planning_time_s)
          << "," << number(r.max_plan_risk) << "," << r.num_samples << ","
          << (r.update.replanned ? 1 : 0) << "," << r.update.solver_iterations << ","
          << number(r.tracking_error_m) << "," << (r.update.plan_usable ? 1 : 0) << ","
          << toString(r.status) << "," << toString(r.rejected_by) << ","
          << number(r.executed_plan_risk) << ",";
      if (r.update.global_search) {
        const GlobalSearchRecord& g = *r.update.global_search;
        out << g.trigger << "," << number(1e3 * g.time_s) << "," << g.candidates << ","
            << g.passed << "," << g.winner << ",";
      } else {
        out << ",0,0,0,0,";
      }
      if (r.update.certified) {  // cautious mode: the certified set and the target planned to
        const CertifiedSetRecord& c = *r.update.certified;
        out << number(c.area_m2) << "," << c.kind << "," << number(c.target.x()) << ","
            << number(c.target.y()) << ",";
      } else {
        out << "0,,0,0,";
      }
      out << (r.update.replan_trigger ? 1 : 0) << "," << trigger_count << ","
          << (r.interrupted ? 1 : 0) << "\n";
      per_step.push_back(1e3 * r.update.planning_time_s);
    }
    file.commit();
  }
  timing["planning_time_per_step_ms"] = per_step;
  writeText(root, "timing.json", timing.dump(2) + "\n");
  writeText(root, "metrics.json", metricsToJson(result.metrics) + "\n");

  nlohmann::ordered_json run;
  // Written last: "complete" only once every data file is in place; with figures to follow,
  // the CLI sets it after the plotting script has finished (markRunComplete).
  run["status"] = description_.figures_to_follow ? "drawing figures" : "complete";
  run["scenario"] = description_.scenario_name;
  run["planner"] = description_.planner;
  run["robot"] = description_.robot;
  run["alpha"] = description_.alpha;
  run["risk_metric"] = description_.risk_metric;
  run["beta"] = description_.beta;
  run["bounds"] = {{"min", {description_.bounds.min.x(), description_.bounds.min.y()}},
                   {"max", {description_.bounds.max.x(), description_.bounds.max.y()}}};
  run["robot_radius"] = description_.robot_radius;
  run["start"] = vectorJson(description_.start);
  run["goal"] = vectorJson(description_.goal);
  // Snapshots the run never reached (it ended early) are dropped: the plotter needs each one
  // in steps.csv.
  nlohmann::json snapshots = nlohmann::json::array();
  for (int step : description_.snapshot_steps) {
    for (const StepRecord& r : result.steps) {
      if (r.step == step) {
        snapshots.push_back(step);
        break;
      }
    }
  }
  run["snapshot_steps"] = snapshots;
  run["animation"] = description_.animation;
  writeText(root, "run.json", run.dump(2) + "\n");
}

}  // namespace riskplan
