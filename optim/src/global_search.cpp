#include "riskplan/core/format.h"
#include "riskplan/optim/global_search.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <queue>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>

namespace riskplan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwoPi = 6.28318530717958647692;
constexpr double kSqrt2 = 1.41421356237309504880;
constexpr long kMaxCells = 1L << 26;
constexpr double kEndpointTolerance = 1e-6;  // m, converter: path ends vs start/goal
constexpr int kClockCheckPeriod = 64;        // pops between time-budget checks

constexpr unsigned char kObstacleBit = 1;   // SDF < clearance or too close to a bound
constexpr unsigned char kForbiddenBit = 2;  // forbidden(x) or f ≥ blocked_cost_threshold

double unwrapNear(double angle_rad, double reference_rad) {
  return reference_rad + std::remainder(angle_rad - reference_rad, kTwoPi);
}

// Adds the signed crossings of segment a→b with every hole's cut {x = P.x, y > P.y}: +1 when
// moving −x (counter-clockwise about P), −1 when moving +x. Points with x ≥ P.x count as the
// right side (half-open), so a path running along the cut's line is counted once.
void addCrossings(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                  const std::vector<HomotopyHole>& holes, int* h) {
  for (std::size_t k = 0; k < holes.size(); ++k) {
    const Eigen::Vector2d& p = holes[k].point;
    const bool a_right = a.x() >= p.x();
    const bool b_right = b.x() >= p.x();
    if (a_right == b_right) continue;
    const double y = a.y() + (p.x() - a.x()) * (b.y() - a.y()) / (b.x() - a.x());
    if (y > p.y()) h[k] += b_right ? -1 : 1;
  }
}

// The blocked/free grid, the cell-centre cost cache and the geometric tests on it.
class SearchGrid {
 public:
  SearchGrid(const World& world, const PlanarCost& cost, const PlanarPredicate& forbidden,
             const GlobalSearchSettings& settings)
      : world_(world),
        cost_fn_(cost),
        clearance_(settings.clearance_m),
        res_(settings.resolution_m),
        origin_(world.bounds.min) {
    const Eigen::Vector2d extent = world.bounds.max - world.bounds.min;
    if (!(extent.array() > 0.0).all()) {
      throw std::invalid_argument("globalSearch: world bounds are empty");
    }
    width_ = std::max(2, static_cast<int>(std::ceil(extent.x() / res_ - 1e-9)));
    height_ = std::max(2, static_cast<int>(std::ceil(extent.y() / res_ - 1e-9)));
    if (static_cast<long>(width_) * height_ > kMaxCells) {
      throw std::invalid_argument("globalSearch: resolution_m = " + formatSignificant(res_, 4) +
                                  " gives more than 2^26 cells");
    }
    const int n = numCells();
    blocked_.assign(n, 0);
    cost_.assign(n, std::numeric_limits<double>::quiet_NaN());
    const bool eager_cost = std::isfinite(settings.blocked_cost_threshold);
    for (int cell = 0; cell < n; ++cell) {
      const Eigen::Vector2d c = centre(cell);
      if (!insideShrunkBounds(c) || world.sdf.distance(c) < clearance_) {
        blocked_[cell] = kObstacleBit;
        continue;
      }
      if (forbidden && forbidden(c)) {
        blocked_[cell] = kForbiddenBit;
      } else if (eager_cost && cellCost(cell) >= settings.blocked_cost_threshold) {
        blocked_[cell] = kForbiddenBit;
      }
    }
  }

  int width() const { return width_; }
  int height() const { return height_; }
  int numCells() const { return width_ * height_; }
  double resolution() const { return res_; }
  double clearance() const { return clearance_; }
  long evaluations() const { return evaluations_; }
  unsigned char blockedBits(int cell) const { return blocked_[cell]; }

  Eigen::Vector2d centre(int cell) const {
    return origin_ + res_ * Eigen::Vector2d(cell % width_ + 0.5, cell / width_ + 0.5);
  }
  // −1 outside the grid.
  int cellOf(const Eigen::Vector2d& p) const {
    const double u = std::floor((p.x() - origin_.x()) / res_);
    const double v = std::floor((p.y() - origin_.y()) / res_);
    if (!(u >= 0.0 && v >= 0.0 && u < width_ && v < height_)) return -1;
    return static_cast<int>(v) * width_ + static_cast<int>(u);
  }

  bool insideShrunkBounds(const Eigen::Vector2d& p) const {
    return (p.array() >= world_.bounds.min.array() + clearance_).all() &&
           (p.array() <= world_.bounds.max.array() - clearance_).all();
  }

  // f at the cell centre, evaluated on first use.
  double cellCost(int cell) {
    double& value = cost_[cell];
    if (std::isnan(value)) {
      if (!cost_fn_) {
        value = 1.0;
      } else {
        const Eigen::Vector2d c = centre(cell);
        value = cost_fn_(c);
        ++evaluations_;
        if (std::isnan(value) || value < 1.0) {
          throw std::invalid_argument("globalSearch: cost f" + formatPoint(c, 3) + " = " +
                                      formatSignificant(value, 4) + " must be ≥ 1 (or +inf)");
        }
      }
    }
    return value;
  }

  bool cellFree(int cell) { return blocked_[cell] == 0 && std::isfinite(cellCost(cell)); }

  // Bilinear f between cell centres; corners with f = +∞ are left out (weights renormalised),
  // +∞ only if all four are.
  double costAt(const Eigen::Vector2d& p) {
    const double u = (p.x() - origin_.x()) / res_ - 0.5;
    const double v = (p.y() - origin_.y()) / res_ - 0.5;
    const int i0 = std::clamp(static_cast<int>(std::floor(u)), 0, width_ - 2);
    const int j0 = std::clamp(static_cast<int>(std::floor(v)), 0, height_ - 2);
    const double tx = std::clamp(u - i0, 0.0, 1.0);
    const double ty = std::clamp(v - j0, 0.0, 1.0);
    const int cells[4] = {j0 * width_ + i0, j0 * width_ + i0 + 1, (j0 + 1) * width_ + i0,
                          (j0 + 1) * width_ + i0 + 1};
    const double weights[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
    double sum = 0.0;
    double weight_sum = 0.0;
    for (int k = 0; k < 4; ++k) {
      const double f = cellCost(cells[k]);
      if (!std::isfinite(f)) continue;
      sum += weights[k] * f;
      weight_sum += weights[k];
    }
    if (weight_sum > 0.0) return sum / weight_sum;
    for (int k = 0; k < 4; ++k) {
      if (std::isfinite(cellCost(cells[k]))) return cellCost(cells[k]);  // zero-weight corner
    }
    return kInf;
  }

  // ∫ f ds along a→b, trapezoid rule with steps ≤ res/4.
  double segmentCost(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const double length = (b - a).norm();
    if (length == 0.0) return 0.0;
    const int steps = std::max(1, static_cast<int>(std::ceil(length / (0.25 * res_))));
    double sum = 0.5 * (costAt(a) + costAt(b));
    for (int s = 1; s < steps; ++s) sum += costAt(a + (b - a) * (static_cast<double>(s) / steps));
    return sum * length / steps;
  }

  // Every sample (step ≤ res/4, both ends included) in a free cell, inside the shrunk bounds
  // and at SDF ≥ clearance.
  bool segmentClear(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (0.25 * res_))));
    for (int s = 0; s <= steps; ++s) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(s) / steps);
      if (!insideShrunkBounds(p)) return false;
      const int cell = cellOf(p);
      if (cell < 0 || !cellFree(cell)) return false;
      if (world_.sdf.distance(p) < clearance_) return false;
    }
    return true;
  }

 private:
  const World& world_;
  const PlanarCost& cost_fn_;
  double clearance_;
  double res_;
  Eigen::Vector2d origin_;
  int width_ = 0;
  int height_ = 0;
  std::vector<unsigned char> blocked_;
  std::vector<double> cost_;  // NaN: not evaluated yet
  long evaluations_ = 0;
};

// 8-connected components of blocked cells; those not touching the grid border (and not
// smaller than min_hole_area_m2) become holes, P_k at the left-edge midpoint of the
// component's first cell in row-major order.
std::vector<HomotopyHole> findHoles(const SearchGrid& grid, double min_hole_area_m2,
                                    std::vector<int>* hole_column, std::vector<int>* hole_row) {
  const int w = grid.width();
  const int h = grid.height();
  std::vector<int> label(grid.numCells(), -1);
  std::vector<int> stack;
  std::vector<HomotopyHole> holes;
  int next_label = 0;
  for (int seed = 0; seed < grid.numCells(); ++seed) {
    if (grid.blockedBits(seed) == 0 || label[seed] >= 0) continue;
    HomotopyHole hole;
    bool touches_border = false;
    label[seed] = next_label;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const int cell = stack.back();
      stack.pop_back();
      const int ix = cell % w;
      const int iy = cell / w;
      ++hole.num_cells;
      hole.has_obstacle |= (grid.blockedBits(cell) & kObstacleBit) != 0;
      hole.has_forbidden |= (grid.blockedBits(cell) & kForbiddenBit) != 0;
      if (ix == 0 || iy == 0 || ix == w - 1 || iy == h - 1) touches_border = true;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int jx = ix + dx;
          const int jy = iy + dy;
          if (jx < 0 || jy < 0 || jx >= w || jy >= h) continue;
          const int other = jy * w + jx;
          if (grid.blockedBits(other) == 0 || label[other] >= 0) continue;
          label[other] = next_label;
          stack.push_back(other);
        }
      }
    }
    ++next_label;
    const double area = hole.num_cells * grid.resolution() * grid.resolution();
    if (touches_border || area < min_hole_area_m2) continue;
    const int ix = seed % w;
    const int iy = seed / w;
    hole.point = grid.centre(seed) - Eigen::Vector2d(0.5 * grid.resolution(), 0.0);
    holes.push_back(hole);
    hole_column->push_back(ix);
    hole_row->push_back(iy);
  }
  return holes;
}

// Interned signature vectors h (entries in {−1, 0, 1}) and the transitions between them.
class SignatureTable {
 public:
  SignatureTable(int num_holes, int max_signatures)
      : num_holes_(num_holes), max_signatures_(max_signatures) {}

  int intern(const std::vector<int>& h) {
    for (int value : h) {
      if (value < -1 || value > 1) return -1;
    }
    const auto found = index_.find(h);
    if (found != index_.end()) return found->second;
    if (static_cast<int>(signatures_.size()) >= max_signatures_) {
      saturated_ = true;
      return -1;
    }
    const int id = static_cast<int>(signatures_.size());
    signatures_.push_back(h);
    index_.emplace(h, id);
    return id;
  }

  // Signature after crossing hole k's cut in direction delta (±1); −1 if pruned.
  int step(int id, int k, int delta) {
    const std::uint64_t key =
        (static_cast<std::uint64_t>(id) * num_holes_ + k) * 2 + (delta > 0 ? 1 : 0);
    const auto found = transitions_.find(key);
    if (found != transitions_.end()) return found->second;
    std::vector<int> h = signatures_[id];
    h[k] += delta;
    const int next = intern(h);
    transitions_.emplace(key, next);
    return next;
  }

  const std::vector<int>& signature(int id) const { return signatures_[id]; }
  int size() const { return static_cast<int>(signatures_.size()); }
  bool saturated() const { return saturated_; }

 private:
  int num_holes_;
  int max_signatures_;
  bool saturated_ = false;
  std::vector<std::vector<int>> signatures_;
  std::map<std::vector<int>, int> index_;
  std::unordered_map<std::uint64_t, int> transitions_;
};

// The cell a start or goal point is attached to: its own if free, else the free 8-neighbour
// with the nearest centre. −1 (and *reason) if the point itself is unusable or no cell is free.
int attachCell(SearchGrid& grid, const World& world, const Eigen::Vector2d& p, const char* name,
               std::string* reason) {
  if (!world.bounds.contains(p)) {
    *reason = std::string(name) + " " + formatPoint(p, 3) + " is outside the world bounds";
    return -1;
  }
  const double sdf = world.sdf.distance(p);
  if (sdf < 0.0) {
    *reason = std::string(name) + " " + formatPoint(p, 3) + " is inside an obstacle (SDF " +
              formatSignificant(sdf, 4) + " m)";
    return -1;
  }
  const int own = grid.cellOf(p);
  if (own >= 0 && grid.cellFree(own)) return own;
  int best = -1;
  double best_distance = kInf;
  if (own >= 0) {
    const int ix = own % grid.width();
    const int iy = own / grid.width();
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int jx = ix + dx;
        const int jy = iy + dy;
        if (jx < 0 || jy < 0 || jx >= grid.width() || jy >= grid.height()) continue;
        const int cell = jy * grid.width() + jx;
        if (!grid.cellFree(cell)) continue;
        const double distance = (grid.centre(cell) - p).norm();
        if (distance < best_distance) {
          best_distance = distance;
          best = cell;
        }
      }
    }
  }
  if (best < 0) {
    const unsigned char bits = own >= 0 ? grid.blockedBits(own) : kObstacleBit;
    const char* why = (bits & kObstacleBit)    ? "closer than the clearance to an obstacle or bound"
                      : (bits & kForbiddenBit) ? "in a forbidden or unacceptable-cost region"
                                               : "at a point of infinite cost";
    *reason = std::string(name) + " " + formatPoint(p, 3) + " is " + why + " (SDF " +
              formatSignificant(sdf, 4) + " m, clearance " + formatSignificant(grid.clearance(), 4) +
              " m) and no neighbouring cell is free";
  }
  return best;
}

struct Candidate {
  std::vector<Eigen::Vector2d> raw;  // start, cell centres, goal
  std::vector<int> signature;
};

// One greedy string-pulling pass: from each anchor, the farthest point whose shortcut is
// clear, crosses the cuts as the replaced sub-path does (same class) and costs at most
// (1 + tolerance) × that sub-path. Consecutive points are always kept as they are.
std::vector<Eigen::Vector2d> pullString(SearchGrid& grid, const std::vector<Eigen::Vector2d>& raw,
                                        const std::vector<HomotopyHole>& holes, double tolerance) {
  const std::size_t n = raw.size();
  const std::size_t num_holes = holes.size();
  std::vector<double> prefix_cost(n, 0.0);
  std::vector<int> prefix_crossings(n * num_holes, 0);  // [m·K + k]: crossings of raw[0..m]
  for (std::size_t m = 1; m < n; ++m) {
    prefix_cost[m] = prefix_cost[m - 1] + grid.segmentCost(raw[m - 1], raw[m]);
    std::copy_n(prefix_crossings.begin() + (m - 1) * num_holes, num_holes,
                prefix_crossings.begin() + m * num_holes);
    addCrossings(raw[m - 1], raw[m], holes, prefix_crossings.data() + m * num_holes);
  }
  std::vector<int> crossings(num_holes);
  auto acceptable = [&](std::size_t i, std::size_t j) {
    std::fill(crossings.begin(), crossings.end(), 0);
    addCrossings(raw[i], raw[j], holes, crossings.data());
    for (std::size_t k = 0; k < num_holes; ++k) {
      if (crossings[k] !=
          prefix_crossings[j * num_holes + k] - prefix_crossings[i * num_holes + k]) {
        return false;
      }
    }
    if (!grid.segmentClear(raw[i], raw[j])) return false;
    return grid.segmentCost(raw[i], raw[j]) <=
           (1.0 + tolerance) * (prefix_cost[j] - prefix_cost[i]);
  };
  std::vector<Eigen::Vector2d> pulled{raw.front()};
  std::size_t i = 0;
  while (i + 1 < n) {
    std::size_t next = i + 1;
    if (n - 1 > i + 1 && acceptable(i, n - 1)) {
      next = n - 1;
    } else {
      // Gallop (i + 2, i + 3, i + 5, i + 9, ...) to the first unacceptable point, then bisect:
      // O(log n) segment checks per anchor instead of O(n). Acceptability is not strictly
      // monotone in j, so this finds a good, not always the farthest, shortcut.
      std::size_t bad = n - 1;
      for (std::size_t step = 1; i + 1 + step < n - 1; step *= 2) {
        if (!acceptable(i, i + 1 + step)) {
          bad = i + 1 + step;
          break;
        }
        next = i + 1 + step;
      }
      while (bad - next > 1) {
        const std::size_t mid = next + (bad - next) / 2;
        (acceptable(i, mid) ? next : bad) = mid;
      }
    }
    pulled.push_back(raw[next]);
    i = next;
  }
  return pulled;
}

// Two passes: on the grid path, then on the first result resampled at ≤ res, so that corners
// left at cell centres can slide along the pulled segments.
GlobalPath smoothPath(SearchGrid& grid, const Candidate& candidate,
                      const std::vector<HomotopyHole>& holes, double tolerance) {
  // Drop repeated points (the start or goal may sit on its cell centre).
  std::vector<Eigen::Vector2d> raw;
  for (const Eigen::Vector2d& p : candidate.raw) {
    if (raw.empty() || (p - raw.back()).norm() > 0.0) raw.push_back(p);
  }
  if (raw.size() == 1) raw.push_back(raw.front());
  GlobalPath path;
  path.signature = candidate.signature;
  for (std::size_t m = 1; m < raw.size(); ++m)
    path.grid_cost += grid.segmentCost(raw[m - 1], raw[m]);

  const std::vector<Eigen::Vector2d> first = pullString(grid, raw, holes, tolerance);
  std::vector<Eigen::Vector2d> resampled{first.front()};
  for (std::size_t m = 1; m < first.size(); ++m) {
    const int steps = std::max(
        1, static_cast<int>(std::ceil((first[m] - first[m - 1]).norm() / grid.resolution())));
    for (int s = 1; s <= steps; ++s) {
      resampled.push_back(first[m - 1] +
                          (first[m] - first[m - 1]) * (static_cast<double>(s) / steps));
    }
  }
  path.waypoints = pullString(grid, resampled, holes, tolerance);
  for (std::size_t m = 1; m < path.waypoints.size(); ++m) {
    path.cost += grid.segmentCost(path.waypoints[m - 1], path.waypoints[m]);
    path.length_m += (path.waypoints[m] - path.waypoints[m - 1]).norm();
  }
  if (homotopySignature(path.waypoints, holes) != path.signature) {
    throw std::logic_error("globalSearch: smoothing changed the homotopy signature");
  }
  return path;
}

void validate(const GlobalSearchSettings& s, const Eigen::Vector2d& start,
              const Eigen::Vector2d& goal) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("globalSearch: " + what); };
  if (!start.allFinite()) fail("start must be finite");
  if (!goal.allFinite()) fail("goal must be finite");
  if (!(s.resolution_m > 0.0) || !std::isfinite(s.resolution_m)) {
    fail("resolution_m = " + formatSignificant(s.resolution_m, 4) + " must be positive");
  }
  if (!(s.clearance_m >= 0.0) || !std::isfinite(s.clearance_m)) {
    fail("clearance_m = " + formatSignificant(s.clearance_m, 4) + " must be non-negative");
  }
  if (s.max_candidates < 1) fail("max_candidates must be at least 1");
  if (!(s.time_budget_s > 0.0)) fail("time_budget_s must be positive");
  if (!(s.blocked_cost_threshold > 1.0)) fail("blocked_cost_threshold must exceed 1");
  if (!(s.max_cost_ratio >= 1.0)) fail("max_cost_ratio must be at least 1");
  if (!(s.smoothing_cost_tolerance >= 0.0)) fail("smoothing_cost_tolerance must be ≥ 0");
  if (!(s.min_hole_area_m2 >= 0.0)) fail("min_hole_area_m2 must be ≥ 0");
  if (s.max_signatures < 1) fail("max_signatures must be at least 1");
}

}  // namespace

std::string toString(GlobalSearchStatus status) {
  switch (status) {
    case GlobalSearchStatus::kOk:
      return "ok";
    case GlobalSearchStatus::kStartBlocked:
      return "start blocked";
    case GlobalSearchStatus::kGoalBlocked:
      return "goal blocked";
    case GlobalSearchStatus::kUnreachable:
      return "unreachable";
    case GlobalSearchStatus::kTimeBudgetExceeded:
      return "time budget exceeded";
  }
  return "unknown";
}

std::vector<int> homotopySignature(const std::vector<Eigen::Vector2d>& polyline,
                                   const std::vector<HomotopyHole>& holes) {
  std::vector<int> h(holes.size(), 0);
  for (std::size_t m = 1; m < polyline.size(); ++m) {
    addCrossings(polyline[m - 1], polyline[m], holes, h.data());
  }
  return h;
}

GlobalSearchResult globalSearch(const World& world, const PlanarCost& cost,
                                const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                const GlobalSearchSettings& settings,
                                const PlanarPredicate& forbidden) {
  validate(settings, start, goal);
  const auto clock_start = std::chrono::steady_clock::now();
  auto elapsed_s = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  };

  SearchGrid grid(world, cost, forbidden, settings);
  GlobalSearchResult result;
  result.grid_width = grid.width();
  result.grid_height = grid.height();
  std::vector<int> hole_column;
  std::vector<int> hole_row;
  result.holes = findHoles(grid, settings.min_hole_area_m2, &hole_column, &hole_row);
  const int num_holes = static_cast<int>(result.holes.size());
  auto finish = [&](GlobalSearchStatus status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    result.cost_evaluations = grid.evaluations();
    return result;
  };

  std::string reason;
  const int start_cell = attachCell(grid, world, start, "start", &reason);
  if (start_cell < 0) return finish(GlobalSearchStatus::kStartBlocked, reason);
  if (forbidden && forbidden(goal)) {
    return finish(GlobalSearchStatus::kGoalBlocked, "goal " + formatPoint(goal, 3) + " is forbidden");
  }
  const int goal_cell = attachCell(grid, world, goal, "goal", &reason);
  if (goal_cell < 0) return finish(GlobalSearchStatus::kGoalBlocked, reason);

  // Cuts per column boundary: hole k's cut lies on the boundary left of column hole_column[k].
  const int w = grid.width();
  std::vector<std::vector<int>> cuts_at_boundary(w + 1);
  for (int k = 0; k < num_holes; ++k) cuts_at_boundary[hole_column[k]].push_back(k);

  SignatureTable signatures(num_holes, settings.max_signatures);
  std::vector<int> start_h(num_holes, 0);
  addCrossings(start, grid.centre(start_cell), result.holes, start_h.data());
  std::vector<int> goal_h(num_holes, 0);
  addCrossings(grid.centre(goal_cell), goal, result.holes, goal_h.data());
  const int start_sig = signatures.intern(start_h);

  // Per-signature dense arrays, allocated when a signature first appears.
  const long num_cells = grid.numCells();
  std::vector<std::vector<double>> g_cost;
  std::vector<std::vector<std::int64_t>> parent;
  std::vector<std::vector<unsigned char>> closed;
  auto ensureSignature = [&](int sig) {
    while (static_cast<int>(g_cost.size()) <= sig) {
      g_cost.emplace_back(num_cells, kInf);
      parent.emplace_back(num_cells, -1);
      closed.emplace_back(num_cells, 0);
    }
  };

  struct Entry {
    double f;
    std::uint64_t order;  // FIFO among equal f: deterministic
    std::int64_t state;   // sig · cells + cell
  };
  auto later = [](const Entry& a, const Entry& b) {
    return a.f > b.f || (a.f == b.f && a.order > b.order);
  };
  std::priority_queue<Entry, std::vector<Entry>, decltype(later)> open(later);
  std::uint64_t order = 0;
  const Eigen::Vector2d goal_centre = grid.centre(goal_cell);
  auto heuristic = [&](int cell) { return (grid.centre(cell) - goal_centre).norm(); };

  ensureSignature(start_sig);
  g_cost[start_sig][start_cell] = 0.0;
  open.push({heuristic(start_cell), order++, start_sig * num_cells + start_cell});

  std::vector<Candidate> candidates;
  double best_goal_cost = kInf;
  const double res = grid.resolution();
  while (!open.empty()) {
    const Entry top = open.top();
    open.pop();
    const int sig = static_cast<int>(top.state / num_cells);
    const int cell = static_cast<int>(top.state % num_cells);
    if (closed[sig][cell]) continue;
    closed[sig][cell] = 1;
    ++result.expansions;
    if (result.expansions % kClockCheckPeriod == 0 && elapsed_s() > settings.time_budget_s) {
      result.budget_exhausted = true;
      break;
    }
    if (top.f > settings.max_cost_ratio * best_goal_cost) break;
    const double g = g_cost[sig][cell];
    if (cell == goal_cell) {
      Candidate candidate;
      for (std::int64_t s = top.state; s >= 0;
           s = parent[static_cast<int>(s / num_cells)][s % num_cells]) {
        candidate.raw.push_back(grid.centre(static_cast<int>(s % num_cells)));
      }
      candidate.raw.push_back(start);
      std::reverse(candidate.raw.begin(), candidate.raw.end());
      candidate.raw.push_back(goal);
      candidate.signature = signatures.signature(sig);
      for (int k = 0; k < num_holes; ++k) candidate.signature[k] += goal_h[k];
      candidates.push_back(std::move(candidate));
      best_goal_cost = std::min(best_goal_cost, g);
      if (static_cast<int>(candidates.size()) >= settings.max_candidates) break;
    }
    const int ix = cell % w;
    const int iy = cell / w;
    const double f_here = grid.cellCost(cell);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int jx = ix + dx;
        const int jy = iy + dy;
        if (jx < 0 || jy < 0 || jx >= w || jy >= grid.height()) continue;
        const int next = jy * w + jx;
        if (!grid.cellFree(next)) continue;
        if (dx != 0 && dy != 0 && (!grid.cellFree(iy * w + jx) || !grid.cellFree(jy * w + ix))) {
          continue;  // no corner cutting
        }
        int next_sig = sig;
        if (dx != 0) {
          // Crossing hole k's cut ⟺ the edge spans its boundary column above P_k:
          // the crossing height (iy + jy)/2 (in rows) exceeds the representative row.
          for (int k : cuts_at_boundary[std::max(ix, jx)]) {
            if (iy + jy > 2 * hole_row[k] && next_sig >= 0) {
              next_sig = signatures.step(next_sig, k, dx > 0 ? -1 : 1);
            }
          }
          if (next_sig < 0) continue;
          ensureSignature(next_sig);
        }
        if (closed[next_sig][next]) continue;
        const double step = (dx != 0 && dy != 0 ? kSqrt2 : 1.0) * res;
        const double next_g = g + step * 0.5 * (f_here + grid.cellCost(next));
        if (next_g < g_cost[next_sig][next]) {
          g_cost[next_sig][next] = next_g;
          parent[next_sig][next] = top.state;
          open.push({next_g + heuristic(next), order++, next_sig * num_cells + next});
        }
      }
    }
  }

  for (const Candidate& candidate : candidates) {
    result.paths.push_back(
        smoothPath(grid, candidate, result.holes, settings.smoothing_cost_tolerance));
  }
  std::sort(result.paths.begin(), result.paths.end(), [](const GlobalPath& a, const GlobalPath& b) {
    return a.cost < b.cost || (a.cost == b.cost && a.signature < b.signature);
  });
  if (!result.paths.empty()) return finish(GlobalSearchStatus::kOk, "");
  if (result.budget_exhausted) {
    return finish(GlobalSearchStatus::kTimeBudgetExceeded,
                  "time budget " + formatSignificant(settings.time_budget_s, 4) + " s ran out after " +
                      std::to_string(result.expansions) + " expansions, before reaching the goal");
  }
  int obstacle_cells = 0;
  int forbidden_cells = 0;
  for (int cell = 0; cell < grid.numCells(); ++cell) {
    obstacle_cells += (grid.blockedBits(cell) & kObstacleBit) != 0;
    forbidden_cells += (grid.blockedBits(cell) & kForbiddenBit) != 0;
  }
  return finish(GlobalSearchStatus::kUnreachable,
                "goal " + formatPoint(goal, 3) + " is not connected to start " + formatPoint(start, 3) +
                    " through free cells (" + std::to_string(result.expansions) +
                    " states explored; blocked cells: " + std::to_string(obstacle_cells) +
                    " by obstacles or bounds at clearance " + formatSignificant(grid.clearance(), 4) +
                    " m, " + std::to_string(forbidden_cells) + " forbidden or unacceptable cost" +
                    (signatures.saturated() ? "; max_signatures reached" : "") + ")");
}

Trajectory initialTrajectoryFromPath(const GlobalPath& path, const Eigen::VectorXd& start_q,
                                     const Eigen::VectorXd& goal_q, int num_intervals,
                                     double nominal_speed_mps, double* total_time_s) {
  const int d = static_cast<int>(start_q.size());
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("initialTrajectoryFromPath: " + what);
  };
  if ((d != 2 && d != 3) || goal_q.size() != d) {
    fail("start and goal must both have length 2 or 3, got " + std::to_string(d) + " and " +
         std::to_string(goal_q.size()));
  }
  if (!start_q.allFinite() || !goal_q.allFinite()) fail("start and goal must be finite");
  if (num_intervals < 2) fail("num_intervals = " + std::to_string(num_intervals) + " must be ≥ 2");
  if (!(nominal_speed_mps > 0.0) || !std::isfinite(nominal_speed_mps)) {
    fail("nominal_speed_mps = " + formatSignificant(nominal_speed_mps, 4) + " must be positive");
  }
  if (path.waypoints.size() < 2) fail("the path needs at least 2 waypoints");
  if ((path.waypoints.front() - start_q.head<2>()).norm() > kEndpointTolerance ||
      (path.waypoints.back() - goal_q.head<2>()).norm() > kEndpointTolerance) {
    fail("start " + formatPoint(start_q.head<2>(), 3) + " or goal " + formatPoint(goal_q.head<2>(), 3) +
         " does not match the path's ends");
  }
  double length = 0.0;
  for (std::size_t m = 1; m < path.waypoints.size(); ++m) {
    length += (path.waypoints[m] - path.waypoints[m - 1]).norm();
  }
  if (!(length > 0.0)) fail("the path has zero length");
  const double total_time = length / nominal_speed_mps;
  if (total_time_s != nullptr) *total_time_s = total_time;

  std::vector<Eigen::VectorXd> waypoints;
  waypoints.push_back(start_q);
  for (std::size_t m = 1; m + 1 < path.waypoints.size(); ++m) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(d);
    q.head<2>() = path.waypoints[m];
    waypoints.push_back(q);
  }
  waypoints.push_back(goal_q);
  Trajectory trajectory = polylineTrajectory(waypoints, num_intervals, total_time);

  // Tangents by central differences, so headings and velocities turn gradually at corners.
  for (int i = 1; i < num_intervals; ++i) {
    const Eigen::Vector2d chord = trajectory.q(i + 1).head<2>() - trajectory.q(i - 1).head<2>();
    if (chord.norm() == 0.0) continue;  // keep polylineTrajectory's segment direction
    const Eigen::Vector2d tangent = chord.normalized();
    trajectory.qdot(i).head<2>() = nominal_speed_mps * tangent;
    if (d == 3) {
      trajectory.q(i)[2] = unwrapNear(std::atan2(tangent.y(), tangent.x()), trajectory.q(i - 1)[2]);
    }
  }
  if (d == 3) {
    trajectory.q(num_intervals)[2] = unwrapNear(goal_q[2], trajectory.q(num_intervals - 1)[2]);
    const double dt = trajectory.dt();
    for (int i = 1; i < num_intervals; ++i) {
      trajectory.qdot(i)[2] = (trajectory.q(i + 1)[2] - trajectory.q(i - 1)[2]) / (2.0 * dt);
    }
  }
  return trajectory;
}

}  // namespace riskplan
