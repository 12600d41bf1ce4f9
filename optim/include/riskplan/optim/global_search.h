#pragma once
// Global search on a grid over the known world and a risk cost: the best path in each of up
// to max_candidates distinct homotopy classes, as seeds for the trajectory optimiser
// (docs/math.md#global-search).
//
// Grid. Cells of resolution_m over the world bounds; cell (ix, iy) has its centre at
// bounds.min + ((ix + ½)·res, (iy + ½)·res). A cell is blocked when its centre has
// SDF < clearance_m, is closer than clearance_m to a world bound (the bounds are walls), lies
// in forbidden(x), or has f(x) ≥ blocked_cost_threshold (f = +∞ always blocks). Moves are
// 8-connected between free cells; a diagonal move needs both side cells free (no corner
// cutting), so blocked cells are 8-connected obstacles in the dual sense.
//
// Cost. J = ∫ f ds along the path with f ≥ 1 (the risk cost; f ≡ 1 gives the shortest path).
// A grid edge a→b costs |b − a|·(f(a) + f(b))/2; f is evaluated once per cell centre per call
// and cached. A* with h = |x − goal| is admissible and consistent because f ≥ 1.
//
// Homotopy. Holes are the 8-connected components of blocked cells that do not touch the
// grid's border (components touching it are part of the outer wall, around which no path can
// pass). Each hole k has a representative point P_k = the midpoint of the left edge of its
// lowest-then-leftmost cell, and a cut: the upward ray {x = P_k.x, y > P_k.y}. The signature of
// a path is the vector of its signed crossing counts with the cuts,
//   h_k = Σ_crossings (+1 moving −x, i.e. counter-clockwise about P_k; −1 moving +x),
// For two paths with the same end points, h_k(path₁) − h_k(path₂) is the winding number about
// P_k of the loop path₁ · reversed path₂, i.e. (swept angle₁ − swept angle₂)/2π: paths with
// equal h are homologous in the plane minus the P_k, paths either side of a hole differ in h_k
// (the H-signature of Bhattacharya et al., "Topological constraints in search-based robot path
// planning", Auton. Robots 2012, in its ray-crossing form). No free grid edge passes through
// P_k (its cell is blocked and P_k is an edge midpoint), so h is well defined on grid paths.
// Blocked components that touch each other form one hole: paths cannot pass between them.
//
// Search. A* on the homotopy-augmented graph, state = (cell, h): each move updates h by the
// cuts it crosses, and the first time the goal is popped with a new h is the cheapest path of
// that class (consistent heuristic). The search stops after max_candidates classes, when the
// best open f exceeds max_cost_ratio × the best class's cost, when the open list is empty, or at
// time_budget_s. States with some |h_k| > 1 (a path that winds once round a hole) are pruned:
// such a loop is never a useful candidate and the pruning keeps the state space finite.
//
// Smoothing. Greedy string pulling, twice (on the grid path, then on the result resampled at
// ≤ res): from each anchor, a far waypoint (galloping then bisection) for which the straight
// segment stays in free cells with SDF ≥ clearance_m at every sample (step res/4), crosses the
// cuts exactly as the replaced sub-path does (same class), and costs at most
// (1 + smoothing_cost_tolerance) × the sub-path. J and lengths are reported on the smoothed
// polyline, with f interpolated bilinearly between cached cell-centre values (trapezoid rule,
// step res/4); a few % of the true ∫ f ds for a field smooth on the scale of res.
//
// Clearance of grid edges: SDF is 1-Lipschitz, so an unsmoothed edge between centres with
// SDF ≥ c stays at SDF ≥ c − res/√2; include that in clearance_m's margin at coarse resolution.
// Thread safety: a call holds no state; the callables are called from the calling thread only.

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "riskplan/core/world.h"
#include "riskplan/optim/trajectory.h"

namespace riskplan {

// f(x) ≥ 1 at a planar point (m); +∞ marks an unacceptable point. An empty function means f ≡ 1.
using PlanarCost = std::function<double(const Eigen::Vector2d&)>;
// true where the point is forbidden (e.g. r_β(x) > α). An empty function forbids nothing.
using PlanarPredicate = std::function<bool(const Eigen::Vector2d&)>;

struct GlobalSearchSettings {
  double resolution_m = 0.1;
  double clearance_m = 0.3;  // robot radius + margin, m
  int max_candidates = 4;    // distinct homotopy classes returned, at most
  // Wall-clock cap on the whole call, checked during the search; the grid build (one f per
  // free cell when blocked_cost_threshold is finite) is not interrupted.
  double time_budget_s = 0.05;
  // Cells with f ≥ threshold are blocked and count as obstacles for the homotopy classes.
  // Finite: f is evaluated at every free cell up front (the components must be known before
  // the search). +∞: f is evaluated lazily, only at cells the search touches; cells where f is
  // +∞ are then blocked but do not define classes.
  double blocked_cost_threshold = std::numeric_limits<double>::infinity();
  double max_cost_ratio = 2.0;              // drop classes costing more than ratio × best
  double smoothing_cost_tolerance = 0.005;  // relative J increase a shortcut may cause
  double min_hole_area_m2 = 0.0;  // smaller blocked components stay blocked but define no class
  int max_signatures = 64;        // distinct h vectors the augmented search may create
};

struct HomotopyHole {
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  // P_k, the cut's origin (m)
  int num_cells = 0;
  bool has_obstacle = false;   // contains cells blocked by the SDF
  bool has_forbidden = false;  // contains cells blocked by forbidden(x) or the cost threshold
};

struct GlobalPath {
  std::vector<Eigen::Vector2d> waypoints;  // start, smoothed via points, goal (m)
  double cost = 0.0;                       // J = ∫ f ds on the smoothed polyline
  double length_m = 0.0;
  double grid_cost = 0.0;      // J of the unsmoothed grid path (same integrator as cost)
  std::vector<int> signature;  // h_k per hole of GlobalSearchResult::holes
};

enum class GlobalSearchStatus {
  kOk,                  // at least one path
  kStartBlocked,        // start outside the bounds, in an obstacle, or without a free cell
  kGoalBlocked,         // same for the goal, or the goal is forbidden / unacceptable
  kUnreachable,         // start and goal in different free components
  kTimeBudgetExceeded,  // the budget ran out before the first path
};

struct GlobalSearchResult {
  GlobalSearchStatus status = GlobalSearchStatus::kUnreachable;
  std::string message;            // why, when there is no path
  std::vector<GlobalPath> paths;  // sorted by cost, distinct signatures, ≤ max_candidates
  std::vector<HomotopyHole> holes;
  int grid_width = 0;
  int grid_height = 0;
  long expansions = 0;        // augmented states popped
  long cost_evaluations = 0;  // calls of f
  bool budget_exhausted = false;
  bool ok() const { return status == GlobalSearchStatus::kOk; }
};

std::string toString(GlobalSearchStatus status);

// Throws std::invalid_argument for non-finite start/goal, non-positive resolution or budget,
// negative clearance, max_candidates < 1, a grid over 2^26 cells, or f returning NaN or < 1.
GlobalSearchResult globalSearch(const World& world, const PlanarCost& cost,
                                const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                const GlobalSearchSettings& settings = {},
                                const PlanarPredicate& forbidden = {});

// h_k of a polyline against the holes' cuts (the formula above); for checking a path that was
// modified after the search.
std::vector<int> homotopySignature(const std::vector<Eigen::Vector2d>& polyline,
                                   const std::vector<HomotopyHole>& holes);

// Initial trajectory along a path at nominal speed: T = length / nominal_speed (written to
// *total_time_s if non-null), N + 1 support states evenly spaced in arc length
// (polylineTrajectory), interior velocities = nominal speed × the unit central-difference
// tangent (p_{i+1} − p_{i−1}), both ends at rest, first/last configuration = start_q/goal_q.
// Car (d = 3): interior θ = heading of that tangent, unwrapped from start θ; goal θ is moved
// by a multiple of 2π to the representative nearest the last interior heading, so θ never
// winds. Throws std::invalid_argument for start/goal of different or wrong size (2 or 3),
// positions not matching the path's ends (1e-6 m), a zero-length path, N < 2, speed ≤ 0.
Trajectory initialTrajectoryFromPath(const GlobalPath& path, const Eigen::VectorXd& start_q,
                                     const Eigen::VectorXd& goal_q, int num_intervals,
                                     double nominal_speed_mps, double* total_time_s = nullptr);

}  // namespace riskplan
