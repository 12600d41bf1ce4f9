#pragma once
// Cautious mode's certified set and the frontier point it moves to (docs/math.md#cautious-mode).
//
// Grid. Cells of resolution_m over the world bounds, centres at bounds.min + (i + ½)·res. A
// cell is
//   blocked      its centre has SDF < clearance_m (obstacles and the world's edge, which the
//                SDF includes as walls);
//   known danger μ(c) + c_β σ_n > α − δ: even a reading at c, leaving σ ≈ σ_n, would not
//                certify it at today's mean — sampling cannot open it;
//   certified    r_β(c) = μ + c_β σ ≤ α − δ;
//   uncertain    otherwise (unexplored space, when the prior risk c_β s_f exceeds α − δ).
// Cells farther than kFarLengthScales·ℓ from every sample are classified by the prior alone
// (μ = 0, σ = s_f): there the kernel is below e^{−6} of s_f², so the posterior is the prior to
// a fraction of a hazard unit, and the grid costs one posterior evaluation per cell near the
// data only.
//
// Cost-to-go. Dijkstra from the goal's cell over cells that are neither blocked nor known
// danger, 8-connected, no corner cutting, edge cost = distance: the length of the shortest
// route to the goal that sampling could still open — through unexplored space.
//
// Target. C = the certified cells connected to the robot's cell through certified cells (the
// robot's own cell counts as certified: it stands where it has sensed).
//   1. the goal, when the goal's cell is in C;
//   2. else the cell of C with the least cost-to-go (ties: nearer the robot) that is farther
//      than exhausted_radius_m from every exhausted point, when that is below the robot's own
//      by half a cell — progress toward the goal;
//   3. else a detour: the frontier cell of C (one with an uncertain 8-neighbour of finite
//      cost-to-go, where a reading may grow the set) of least cost-to-go that is farther than
//      exhausted_radius_m from every exhausted point (frontier points already sensed without
//      the set growing toward the goal from there, or targets no plan could reach under the
//      plan check; the caller keeps that list).
// The route there runs through C only (Dijkstra from the robot, then greedy string pulling
// that keeps every sample, every res/4, in C).
// No progress: none of the three exists — every frontier point the robot can reach has been
// sensed — or the goal has no cost-to-go at all (known danger or obstacles close every route).
// Thread safety: a call holds no state.

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "riskplan/core/world.h"
#include "riskplan/gp/risk_cost.h"

namespace riskplan {

struct CertifiedSetSettings {
  double resolution_m = 0.25;
  double clearance_m = 0.3;  // robot radius + margin, m
  double margin = 0.0;       // δ ≥ 0: certified means r_β ≤ α − δ
  double exhausted_radius_m = 0.3;  // detour targets keep this far from exhausted points
};

// Cells beyond this many length scales from every sample are classified by the prior.
constexpr double kFarLengthScales = 3.5;

enum class CellClass : unsigned char { kBlocked, kKnownDanger, kUncertain, kCertified };

struct FrontierTarget {
  enum class Kind {
    kGoal,        // the goal is in the robot's certified component: route ends at the goal
    kFrontier,    // route ends at the certified cell nearest the goal by cost-to-go
    kDetour,      // none is nearer than the robot: route ends at an unexhausted frontier cell
    kNoProgress,  // no target at all (reason says why)
  };
  Kind kind = Kind::kNoProgress;
  std::vector<Eigen::Vector2d> route;  // robot position, string-pulled cell centres, target
  Eigen::Vector2d target = Eigen::Vector2d::Zero();
  double target_cost_to_go_m = std::numeric_limits<double>::infinity();
  double robot_cost_to_go_m = std::numeric_limits<double>::infinity();
  double best_cost_to_go_m = std::numeric_limits<double>::infinity();  // least over C
  double certified_area_m2 = 0.0;  // all certified cells
  double reachable_area_m2 = 0.0;  // those connected to the robot
  std::string reason;              // for kNoProgress
};

// The certified set's cell classes (row-major, ix + iy·width) for figures and tests.
struct CertifiedGrid {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double resolution_m = 0.0;
  int width = 0;
  int height = 0;
  std::vector<CellClass> cells;
};

// Throws std::invalid_argument for a non-positive resolution, negative clearance or margin,
// a non-finite robot or goal position, or a grid over 2^24 cells.
CertifiedGrid classifyCells(const World& world, const RiskCost& risk, double alpha,
                            const CertifiedSetSettings& settings);
FrontierTarget frontierTarget(const World& world, const RiskCost& risk, double alpha,
                              const Eigen::Vector2d& robot, const Eigen::Vector2d& goal,
                              const CertifiedSetSettings& settings,
                              const std::vector<Eigen::Vector2d>& exhausted = {});
// The same on cells already classified (the belief unchanged): the target depends on the
// exhausted points, the classes do not, so a caller trying several targets classifies once.
FrontierTarget frontierTarget(const CertifiedGrid& classified, const Eigen::Vector2d& robot,
                              const Eigen::Vector2d& goal, const CertifiedSetSettings& settings,
                              const std::vector<Eigen::Vector2d>& exhausted = {});

}  // namespace riskplan
