#include "riskplan/optim/certified_set.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <stdexcept>
#include <utility>

#include "riskplan/core/format.h"

namespace riskplan {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSqrt2 = 1.4142135623730951;

struct Grid {
  CertifiedGrid g;
  int index(int ix, int iy) const { return ix + iy * g.width; }
  Eigen::Vector2d centre(int i) const {
    return g.origin + g.resolution_m * Eigen::Vector2d((i % g.width) + 0.5, (i / g.width) + 0.5);
  }
  // The cell holding p, clamped to the grid.
  int cellOf(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d u = (p - g.origin) / g.resolution_m;
    const int ix = std::clamp(static_cast<int>(std::floor(u.x())), 0, g.width - 1);
    const int iy = std::clamp(static_cast<int>(std::floor(u.y())), 0, g.height - 1);
    return index(ix, iy);
  }
};

// Dijkstra over cells where open(i), 8-connected, a diagonal needing both side cells open.
std::vector<double> distances(const Grid& grid, int source, const std::vector<char>& open,
                              std::vector<int>* parent) {
  const int n = grid.g.width * grid.g.height;
  std::vector<double> dist(n, kInf);
  if (parent) parent->assign(n, -1);
  if (!open[source]) return dist;
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  dist[source] = 0.0;
  queue.push({0.0, source});
  const double h = grid.g.resolution_m;
  while (!queue.empty()) {
    const auto [d, i] = queue.top();
    queue.pop();
    if (d > dist[i]) continue;
    const int ix = i % grid.g.width;
    const int iy = i / grid.g.width;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int jx = ix + dx;
        const int jy = iy + dy;
        if (jx < 0 || jy < 0 || jx >= grid.g.width || jy >= grid.g.height) continue;
        const int j = grid.index(jx, jy);
        if (!open[j]) continue;
        if (dx != 0 && dy != 0 && (!open[grid.index(jx, iy)] || !open[grid.index(ix, jy)])) continue;
        const double nd = d + h * (dx != 0 && dy != 0 ? kSqrt2 : 1.0);
        if (nd < dist[j]) {
          dist[j] = nd;
          if (parent) (*parent)[j] = i;
          queue.push({nd, j});
        }
      }
    }
  }
  return dist;
}

// Whether the segment a→b keeps every sample (step res/4, ends included) in an open cell.
bool segmentOpen(const Grid& grid, const std::vector<char>& open, const Eigen::Vector2d& a,
                 const Eigen::Vector2d& b) {
  const double length = (b - a).norm();
  const int pieces = std::max(1, static_cast<int>(std::ceil(length / (0.25 * grid.g.resolution_m))));
  for (int k = 0; k <= pieces; ++k) {
    if (!open[grid.cellOf(a + (b - a) * (static_cast<double>(k) / pieces))]) return false;
  }
  return true;
}

}  // namespace

CertifiedGrid classifyCells(const World& world, const RiskCost& risk, double alpha,
                            const CertifiedSetSettings& settings) {
  if (!(settings.resolution_m > 0.0)) {
    throw std::invalid_argument("certified set: resolution must be positive, got " +
                                formatNumber(settings.resolution_m));
  }
  if (!(settings.clearance_m >= 0.0) || !(settings.margin >= 0.0)) {
    throw std::invalid_argument("certified set: clearance and margin must be non-negative");
  }
  CertifiedGrid g;
  g.origin = world.bounds.min;
  g.resolution_m = settings.resolution_m;
  const Eigen::Vector2d extent = world.bounds.max - world.bounds.min;
  g.width = std::max(1, static_cast<int>(std::ceil(extent.x() / settings.resolution_m)));
  g.height = std::max(1, static_cast<int>(std::ceil(extent.y() / settings.resolution_m)));
  if (static_cast<double>(g.width) * g.height > static_cast<double>(1 << 24)) {
    throw std::invalid_argument("certified set: grid of " + std::to_string(g.width) + " x " +
                                std::to_string(g.height) + " cells is too large");
  }
  Grid grid{g};
  const int n = g.width * g.height;
  grid.g.cells.assign(n, CellClass::kUncertain);

  const GaussianProcess& gp = risk.gp();
  const GpHyperparameters& hp = gp.hyperparameters();
  const RiskMetric& metric = risk.metric();
  const double bound = alpha - settings.margin;
  const double noise_sd = std::sqrt(hp.noise_variance);
  // Near the data: cells within kFarLengthScales·ℓ (a box) of some sample.
  std::vector<char> near(n, 0);
  const int reach = static_cast<int>(std::ceil(kFarLengthScales * hp.length_scale / g.resolution_m));
  for (const Eigen::Vector2d& p : gp.positions()) {
    const int c = grid.cellOf(p);
    const int cx = c % g.width;
    const int cy = c / g.width;
    for (int iy = std::max(0, cy - reach); iy <= std::min(g.height - 1, cy + reach); ++iy) {
      for (int ix = std::max(0, cx - reach); ix <= std::min(g.width - 1, cx + reach); ++ix) {
        near[grid.index(ix, iy)] = 1;
      }
    }
  }
  const double prior_risk = metric.value(0.0, std::sqrt(hp.signal_variance));
  const CellClass far_class = prior_risk <= bound ? CellClass::kCertified : CellClass::kUncertain;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d c = grid.centre(i);
    if (!world.bounds.contains(c) || world.sdf.distance(c) < settings.clearance_m) {
      grid.g.cells[i] = CellClass::kBlocked;
      continue;
    }
    if (!near[i]) {
      grid.g.cells[i] = far_class;
      continue;
    }
    const GpPrediction prediction = gp.predict(c, false);
    if (metric.value(prediction.mean, noise_sd) > bound) {
      grid.g.cells[i] = CellClass::kKnownDanger;
    } else if (metric.value(prediction.mean, prediction.stddev) <= bound) {
      grid.g.cells[i] = CellClass::kCertified;
    }
  }
  return grid.g;
}

FrontierTarget frontierTarget(const World& world, const RiskCost& risk, double alpha,
                              const Eigen::Vector2d& robot, const Eigen::Vector2d& goal,
                              const CertifiedSetSettings& settings,
                              const std::vector<Eigen::Vector2d>& exhausted) {
  if (!robot.allFinite() || !goal.allFinite()) {
    throw std::invalid_argument("certified set: robot and goal positions must be finite");
  }
  return frontierTarget(classifyCells(world, risk, alpha, settings), robot, goal, settings,
                        exhausted);
}

FrontierTarget frontierTarget(const CertifiedGrid& classified, const Eigen::Vector2d& robot,
                              const Eigen::Vector2d& goal, const CertifiedSetSettings& settings,
                              const std::vector<Eigen::Vector2d>& exhausted) {
  if (!robot.allFinite() || !goal.allFinite()) {
    throw std::invalid_argument("certified set: robot and goal positions must be finite");
  }
  const Grid grid{classified};
  const std::vector<CellClass>& cells = grid.g.cells;
  const int n = static_cast<int>(cells.size());
  const double cell_area = grid.g.resolution_m * grid.g.resolution_m;
  FrontierTarget out;

  const int robot_cell = grid.cellOf(robot);
  const int goal_cell = grid.cellOf(goal);
  std::vector<char> passable(n), certified(n);
  for (int i = 0; i < n; ++i) {
    passable[i] = cells[i] != CellClass::kBlocked && cells[i] != CellClass::kKnownDanger;
    certified[i] = cells[i] == CellClass::kCertified;
    if (certified[i]) out.certified_area_m2 += cell_area;
  }
  certified[robot_cell] = 1;  // it stands where it has sensed
  passable[robot_cell] = 1;

  const std::vector<double> to_goal = distances(grid, goal_cell, passable, nullptr);
  std::vector<int> parent;
  const std::vector<double> from_robot = distances(grid, robot_cell, certified, &parent);
  out.robot_cost_to_go_m = to_goal[robot_cell];
  if (!std::isfinite(out.robot_cost_to_go_m)) {
    out.reason = "known danger or obstacles close every route to the goal";
    return out;
  }
  auto fresh = [&](int i) {  // not within exhausted_radius_m of an exhausted point
    const Eigen::Vector2d c = grid.centre(i);
    for (const Eigen::Vector2d& p : exhausted) {
      if ((c - p).norm() <= settings.exhausted_radius_m) return false;
    }
    return true;
  };
  auto better = [&](int i, int than) {
    return than < 0 || to_goal[i] < to_goal[than] - 1e-9 ||
           (std::abs(to_goal[i] - to_goal[than]) <= 1e-9 && from_robot[i] < from_robot[than]);
  };
  int best = -1;        // least cost-to-go in C, not exhausted
  int best_any = robot_cell;  // the same, exhausted or not (the set's reach, for progress records)
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(from_robot[i])) continue;
    out.reachable_area_m2 += cell_area;
    if (better(i, best_any)) best_any = i;
    if (fresh(i) && better(i, best)) best = i;
  }
  out.best_cost_to_go_m = to_goal[best_any];
  const bool goal_reachable = std::isfinite(from_robot[goal_cell]);
  const bool progress =
      best >= 0 && to_goal[best] < out.robot_cost_to_go_m - 0.5 * grid.g.resolution_m;
  bool detour = false;
  if (!goal_reachable && !progress) {
    // A frontier cell of C not yet sensed: an uncertain neighbour a reading there may certify.
    const int w = grid.g.width;
    const int h = grid.g.height;
    auto growable = [&](int i) {
      const int ix = i % w;
      const int iy = i / w;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int jx = ix + dx;
          const int jy = iy + dy;
          if ((dx == 0 && dy == 0) || jx < 0 || jy < 0 || jx >= w || jy >= h) continue;
          const int j = grid.index(jx, jy);
          if (cells[j] == CellClass::kUncertain && j != robot_cell && std::isfinite(to_goal[j])) {
            return true;
          }
        }
      }
      return false;
    };
    int chosen = -1;
    for (int i = 0; i < n; ++i) {
      // Not the robot's own cell: it senses there at every decision anyway.
      if (i == robot_cell || !std::isfinite(from_robot[i]) || !growable(i) || !fresh(i)) continue;
      if (better(i, chosen)) chosen = i;
    }
    if (chosen < 0) {
      out.reason = "no point of the certified set is closer to the goal than the robot (" +
                   formatNumber(out.robot_cost_to_go_m) +
                   " m to go), and every frontier point it can reach has been sensed";
      return out;
    }
    best = chosen;
    detour = true;
  }
  if (goal_reachable) best = goal_cell;
  out.target_cost_to_go_m = to_goal[best];
  // The route: cell centres from the robot's cell to the target, string-pulled.
  std::vector<Eigen::Vector2d> cellsPath;
  for (int i = best; i != -1; i = parent[i]) cellsPath.push_back(grid.centre(i));
  std::reverse(cellsPath.begin(), cellsPath.end());
  cellsPath.front() = robot;
  out.target = goal_reachable ? goal : grid.centre(best);
  cellsPath.back() = out.target;
  out.route.push_back(cellsPath.front());
  std::size_t anchor = 0;
  while (anchor + 1 < cellsPath.size()) {
    std::size_t next = anchor + 1;
    for (std::size_t j = cellsPath.size() - 1; j > anchor + 1; --j) {
      if (segmentOpen(grid, certified, cellsPath[anchor], cellsPath[j])) {
        next = j;
        break;
      }
    }
    out.route.push_back(cellsPath[next]);
    anchor = next;
  }
  if (out.route.size() == 1) out.route.push_back(out.target);
  out.kind = goal_reachable ? FrontierTarget::Kind::kGoal
             : detour       ? FrontierTarget::Kind::kDetour
                            : FrontierTarget::Kind::kFrontier;
  return out;
}

}  // namespace riskplan
