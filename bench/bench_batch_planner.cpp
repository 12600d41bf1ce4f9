// The reference batch problem (GPMP2's 2-D example, docs/math.md#reference-problem):
//   10 m × 10 m world, SDF at 0.05 m cells, origin (0, 0), one circle r = 1.5 m at (5, 5);
//   start (1, 1), goal (9, 9), both at rest; 50 support states (N = 49 intervals) over 10 s;
//   Qc = I, σ_obs = 0.1, ε = 0.3, 5 interpolated checks per interval, straight-line init,
//   Levenberg–Marquardt.
// Point robot: one sphere r = 0.2 m. Car: the same start/goal with θ = π/4, three spheres
// r = 0.2 m at −0.2, 0, 0.2 m along the body axis, nonholonomic σ = 1e-3.
// Timed: TrajectoryOptimizer::optimize (problem construction + Solve + cost breakdown); the
// SDF, the optimiser and the initial trajectory are built outside the loop, the dense check
// once after it for the counters. GPMP2 (GTSAM LM) reports 17 ms, 10 iterations, clearance
// 0.31 m, length 12.25 m on its machine; the goal here is ≤ 8.5 ms.

#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "riskplan/core/occupancy_grid.h"
#include "riskplan/core/robot_model.h"
#include "riskplan/core/world.h"
#include "riskplan/optim/trajectory.h"
#include "riskplan/optim/trajectory_optimizer.h"

namespace riskplan {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::shared_ptr<const World> referenceWorld() {
  static const std::shared_ptr<const World> world = [] {
    ObstacleSet obstacles;
    obstacles.circles.push_back(CircleObstacle{Eigen::Vector2d(5.0, 5.0), 1.5});
    return std::make_shared<const World>(
        makeWorld(rasterize(obstacles, Eigen::Vector2d::Zero(), 0.05, 200, 200)));
  }();
  return world;
}

// Args: car (0/1), sparse (0 = DENSE_QR, 1 = SPARSE_NORMAL_CHOLESKY/SuiteSparse), threads.
void BM_ReferenceBatchProblem(benchmark::State& state) {
  const bool car = state.range(0) != 0;
  const bool sparse = state.range(1) != 0;
  const int threads = static_cast<int>(state.range(2));

  const RobotModel robot =
      car ? RobotModel(RobotType::kCar, {BodySphere{0.2, {-0.2, 0.0}}, BodySphere{0.2, {0.0, 0.0}},
                                         BodySphere{0.2, {0.2, 0.0}}})
          : RobotModel(RobotType::kPoint, {BodySphere{0.2, {0.0, 0.0}}});
  OptimizerSettings settings;  // defaults are the reference problem's
  settings.num_intervals = 49;
  settings.total_time_s = 10.0;
  settings.obstacle_sigma = 0.1;
  settings.obstacle_epsilon_m = 0.3;
  settings.interpolation_points = 5;
  settings.linear_solver = sparse ? ceres::SPARSE_NORMAL_CHOLESKY : ceres::DENSE_QR;
  settings.num_threads = threads;
  settings.compute_report = false;
  const TrajectoryOptimizer optimizer(referenceWorld(), robot, settings);
  Eigen::VectorXd start = Eigen::Vector2d(1.0, 1.0);
  Eigen::VectorXd goal = Eigen::Vector2d(9.0, 9.0);
  if (car) {
    start = Eigen::Vector3d(1.0, 1.0, kPi / 4);
    goal = Eigen::Vector3d(9.0, 9.0, kPi / 4);
  }
  const Trajectory initial = optimizer.initialTrajectory(start, goal);

  OptimizationResult result;
  for (auto _ : state) {
    result = optimizer.optimize(initial);
    benchmark::DoNotOptimize(result.trajectory.data().data());
  }

  const DenseCheck check = optimizer.evaluatePlan(result.trajectory);
  state.counters["iterations"] = result.solver.iterations;
  state.counters["usable"] = result.solver.solution_usable;
  state.counters["collision_free"] = check.collision_free;
  state.counters["clearance_m"] = check.min_clearance_m;
  state.counters["length_m"] = check.path_length_m;
  state.counters["final_cost"] = result.solver.final_cost;
  if (car) state.counters["max_slip_rad"] = check.max_slip_angle_rad;
  state.SetLabel(std::string(car ? "car" : "point") + ", " +
                 (sparse ? "SPARSE_NORMAL_CHOLESKY" : "DENSE_QR") + ", 50 states, M = 5");
}

BENCHMARK(BM_ReferenceBatchProblem)
    ->ArgNames({"car", "sparse", "threads"})
    ->ArgsProduct({{0, 1}, {0, 1}, {1}})
    ->Args({0, 1, 2})
    ->Args({1, 1, 2})
    ->Repetitions(10)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace riskplan
