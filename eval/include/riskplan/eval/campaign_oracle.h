#pragma once
// The campaign's oracle: a planner that knows the true hazard, for the length-ratio baseline.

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
#include "riskplan/eval/campaign_config.h"
#include "riskplan/gp/gaussian_process.h"
#include "riskplan/sim/episode.h"

namespace riskplan {

// The truth GP: noise-free readings g(p) on a square lattice of spacing spacing·ℓ_o over the
// world bounds, kept where p is within margin·w of some source's peak (per axis), with
// ℓ_o = min over sources of min(w₁, w₂)/√2 — a source with w₁ = w₂ = w is then exactly
// k·κ(p, peak) — s_f² = (max gain)² and σ_n² = noise_ratio·s_f². Far from every source the
// GP's zero prior mean is the truth (g < 1e-5·k there). An empty field gives an empty GP.
std::shared_ptr<GaussianProcess> truthGp(const HazardField& hazard, const WorldBounds& bounds,
                                         const OracleSettings& settings);

// The oracle: a plan made once, at the start, knowing the true g, and followed without
// replanning. It is the iGPMP2 batch optimisation (the scenario's planner.igpmp2 settings)
// whose risk cost is the expectation on truthGp (r = μ ≈ g: the truth has no uncertainty to
// hedge) with threshold α′ = α·(1 − alpha_margin) and the scenario's γ and σ_risk, started
// from several initial paths: the global search's best path (globalSearch, the hybrid
// planner's) in each of up to 3 homotopy classes on a grid_resolution_m grid minimising
// ∫ (1 + 1000·max(0, g − α′)/α′) ds among cells whose bounding disc keeps obstacle_epsilon of
// clearance, and the straight line (optimised without risk first, as the risk term alone can
// drag it through an obstacle). Of the plans it keeps the collision-free one that keeps the
// true g ≤ α and is shorter (else the less exposed). The
// episode runs through the same loop and metrics (against α) as every planner.
EpisodeResult runOracleEpisode(const Scenario& scenario, const OracleSettings& settings);

}  // namespace riskplan
