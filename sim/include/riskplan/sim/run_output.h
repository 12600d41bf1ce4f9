#pragma once
// Writes a run directory in the format docs/run_directory.md specifies (the contract
// apps/plot_run.py reads): fields on a grid (the truth, the SDF, and per step the belief r_β
// with the GP's μ and σ), the executed path, every plan, GP samples, triggers, per-step
// records, run.json, metrics.json (deterministic values only) and timing.json (wall times).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "riskplan/core/hazard_field.h"
#include "riskplan/core/world.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/sim/episode.h"

namespace riskplan {

struct RunDescription {
  std::string scenario_name;
  std::string planner;  // "igpmp2" | "bitstar"
  std::string robot;    // "point" | "car"
  double alpha = 0.0;
  std::string risk_metric;  // "cvar" | "var" | "mean"
  double beta = 0.05;
  WorldBounds bounds;
  double robot_radius = 0.0;
  Eigen::VectorXd start;
  Eigen::VectorXd goal;
  std::vector<int> snapshot_steps;
  bool animation = true;
  double field_resolution = 0.1;  // m
  bool figures_to_follow = false;  // run.json says "drawing figures" rather than "complete"
};

// Every file riskplan writes in a run directory is listed, before it appears, in
// out_dir/riskplan_manifest.txt (one relative path a line); `--force` removes exactly those.
extern const char* const kManifestFile;
void appendToManifest(const std::string& out_dir, const std::vector<std::string>& relative_paths);
// The manifest's paths, only those that are relative and stay inside out_dir.
std::vector<std::string> readManifest(const std::string& out_dir);
// run.json's "status": "running" from the start of a replay, "complete" only at the end.
void markRunComplete(const std::string& out_dir);

// Serialises the metrics with fixed key order; every value is a deterministic function of the
// scenario and seed (wall-clock times go to timing.json instead).
std::string metricsToJson(const EpisodeMetrics& metrics, int indent = 2);

class RunRecorder {
 public:
  // Creates out_dir (must not exist or be empty; the CLI enforces --force), writes run.json
  // with "status": "running", and writes the
  // static fields (true hazard, SDF) on the figure grid. Throws std::invalid_argument for a
  // non-positive field resolution and std::runtime_error naming the file it cannot write (as
  // do recordStep and finish).
  RunRecorder(std::string out_dir, RunDescription description, const World& world,
              const HazardField& hazard);

  // Call from the episode progress callback: writes the belief grid (r_β of the GP as it is
  // now) with the GP's mean and σ grids beside it (fields/mean_step_NNNN.csv,
  // fields/sigma_step_NNNN.csv; r_β = μ + c_β σ), and the plan if the step replanned.
  void recordStep(const StepRecord& record, const RiskCost& belief);

  // Everything else, once the episode is over.
  void finish(const EpisodeResult& result) const;

  void setSnapshotSteps(std::vector<int> steps) { description_.snapshot_steps = std::move(steps); }
  const std::string& directory() const { return out_dir_; }

 private:
  std::string out_dir_;
  RunDescription description_;
  HazardField hazard_;
  Eigen::Vector2d grid_origin_;
  int nx_ = 0;
  int ny_ = 0;
};

}  // namespace riskplan
