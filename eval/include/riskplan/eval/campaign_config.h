#pragma once
// A campaign file (docs/campaigns.md) as a struct: the base scenario, the rules episodes are
// drawn by, the oracle's settings and the planner variants; loadCampaign reads it strictly.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "riskplan/core/hazard_field.h"
#include "riskplan/scenario/scenario.h"

namespace riskplan {

// A number drawn uniformly from [min, max]; min == max is a fixed value.
struct ValueRange {
  double min = 0.0;
  double max = 0.0;
};

// A point drawn uniformly from the box [min, max] (per component).
struct BoxRange {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
};

enum class HeadingRule {
  kBase,         // the base scenario's heading
  kRange,        // uniform in heading (a fixed value when min == max), rad
  kTowardsGoal,  // along the straight line start → goal (start and goal alike)
};

// `start:` / `goal:` — where the pose is drawn; absent: the base scenario's pose.
struct PoseRule {
  BoxRange position;
  HeadingRule heading_rule = HeadingRule::kBase;
  ValueRange heading;        // rad, with kRange
  double clearance_m = 0.0;  // every body sphere at least this far from obstacles
};

// `hazard:` — the sources of the true hazard field; absent: the base scenario's sources.
// Each source's parameters are drawn independently (HazardSource, docs/math.md#hazard-model).
struct HazardRule {
  int min_sources = 1;
  int max_sources = 1;
  BoxRange centre;                // (c₁, c₂), m; the peak sits at c + r (sin 2πτ, cos 2πτ)
  ValueRange gain{100.0, 100.0};  // k
  BoxRange width;                 // (w₁, w₂), m; default: HazardSource's 1.1 × 0.9
  ValueRange phase{0.0, 1.0};     // τ
  ValueRange orbit_radius{1.5, 1.5};  // r, m
  // g at the start and at the goal must not exceed this (hazard units); default α/2, so that
  // no episode is lost before the planner has a choice.
  std::optional<double> max_endpoint_hazard;
  // When set: some source's peak lies within this distance (m) of the straight start–goal
  // segment, so that the straight line is hazardous and risk matters.
  std::optional<double> near_line_m;
};

enum class VariantKind { kIgpmp2, kBitStar, kHybrid, kOracle };

// "igpmp2" | "bitstar" | "hybrid" | "oracle".
std::string toString(VariantKind kind);

// One planner setting to compare: the base scenario's `planner:` and `risk:` with the
// variant's entries read over them by the scenario file's own section readers
// (scenario_sections.h), so the keys, names, defaults and checks are a scenario file's.
struct CampaignVariant {
  std::string name;  // [A-Za-z0-9_.-]+, unique in the campaign
  VariantKind kind = VariantKind::kIgpmp2;
  ScenarioPlanner planner;  // the planner keys every episode of this variant runs with
  ScenarioRisk risk;        // likewise the risk keys (α, α_plan and check stay the base's)
  std::optional<double> signal_variance;  // `gp: {signal_variance}`: the belief's prior s_f²
  // Scenario key path ("risk.beta") → where the override is written in the campaign file,
  // so value errors of the resulting scenario point at the campaign line.
  std::map<std::string, SourceLocation> locations;
  SourceLocation location;  // the variant's list entry
  std::string fingerprint;  // hash of its canonical YAML (resume check)
};

// The oracle's knowledge of the truth: a GP holding noise-free readings of g on a lattice
// around every source (see truthGp).
struct OracleSettings {
  double spacing = 0.75;      // lattice spacing, in units of the oracle's length scale ℓ_o
  double margin = 3.5;        // half-size of the sampled box around a peak, in source widths
  double noise_ratio = 1e-6;  // σ_n² / s_f² of the truth GP
  // The oracle plans against α·(1 − alpha_margin): its risk term is a soft penalty that is
  // zero up to the threshold, so planned against α itself its path runs along g = α and
  // overshoots it by ~0.01 % of α, which would count as exceeding α.
  double alpha_margin = 0.05;
  // Cell size of the grid search on the truth that gives the optimiser its initial path, m.
  double grid_resolution_m = 0.1;
};

struct CampaignConfig {
  std::string name;  // default: the file name without extension
  std::string description;
  std::string file;                // as passed to loadCampaign
  std::string base_scenario_path;  // resolved against the campaign file's directory
  Scenario base;                   // loaded and checked
  int episodes = 1;
  std::uint64_t seed = 0;
  int max_draws = 1000;  // attempts per episode before the rules are declared unsatisfiable
  std::optional<PoseRule> start;
  std::optional<PoseRule> goal;
  double min_distance_m = 0.0;  // between the drawn start and goal
  std::optional<HazardRule> hazard;
  OracleSettings oracle;
  std::vector<CampaignVariant> variants;
  // Hash of everything that determines the episodes (rules, seed, base scenario, riskplan
  // version) but not the episode count or the variants.
  std::string family_fingerprint;
  std::map<std::string, SourceLocation> locations;  // key path → where it was written

  SourceLocation locate(const std::string& key_path) const;
  // Index of the oracle variant, −1 when the campaign has none.
  int oracleIndex() const;
};

// Parses and checks a campaign file and its base scenario: unknown keys, wrong types,
// empty ranges, regions outside the world, a BIT* variant on a car or without
// planner.bitstar.max_iterations (a time budget alone is not reproducible), more than one
// oracle, and every variant's scenario passes checkScenarioValues. Throws ScenarioError
// ("file:line:col: key.path: message").
CampaignConfig loadCampaign(const std::string& path);

// ----------------------------------------------------------------------------------------
// Episodes

}  // namespace riskplan
