// Environment module timings on the shipped corridor map (200 × 200 cells, 0.05 m):
// SDF construction, SDF lookups, and the dense collision check.

#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "riskplan/core/collision_checker.h"
#include "riskplan/core/occupancy_grid.h"
#include "riskplan/scenario/map_server_map.h"
#include "riskplan/core/robot_model.h"
#include "riskplan/core/signed_distance_field.h"
#include "riskplan/core/world.h"

namespace riskplan {
namespace {

const OccupancyGrid& corridor() {
  static const OccupancyGrid grid =
      loadMapServerMap(std::string(RISKPLAN_SOURCE_DIR) + "/data/maps/corridor.yaml");
  return grid;
}

std::vector<Eigen::VectorXd> randomConfigurations(int n, int dim) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> coord(0.5, 9.5);
  std::uniform_real_distribution<double> yaw(-3.14, 3.14);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd q(dim);
    q[0] = coord(rng);
    q[1] = coord(rng);
    if (dim == 3) q[2] = yaw(rng);
    qs.push_back(q);
  }
  return qs;
}

void BM_SdfFromOccupancy(benchmark::State& state) {
  const OccupancyGrid& grid = corridor();
  for (auto _ : state) {
    benchmark::DoNotOptimize(SignedDistanceField::fromOccupancy(grid));
  }
  state.SetLabel(std::to_string(grid.width()) + "x" + std::to_string(grid.height()) + " cells");
}
BENCHMARK(BM_SdfFromOccupancy)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_SdfDistanceWithGradient(benchmark::State& state) {
  const SignedDistanceField sdf = SignedDistanceField::fromOccupancy(corridor());
  std::vector<Eigen::Vector2d> points;
  for (const auto& q : randomConfigurations(1024, 2)) points.push_back(q.head<2>());
  std::size_t i = 0;
  Eigen::Vector2d gradient;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sdf.distance(points[i++ & 1023], &gradient));
  }
  state.SetLabel("per lookup");
}
BENCHMARK(BM_SdfDistanceWithGradient)->Repetitions(5)->ReportAggregatesOnly(true);

// Args: number of configurations, number of car body spheres.
void BM_CheckCollisions(benchmark::State& state) {
  const World world = makeWorld(corridor());
  const int n = static_cast<int>(state.range(0));
  const int spheres = static_cast<int>(state.range(1));
  std::vector<BodySphere> body;
  for (int k = 0; k < spheres; ++k) body.push_back(BodySphere{0.2, {0.3 * (k - 1), 0.0}});
  const RobotModel robot(RobotType::kCar, body);
  const std::vector<Eigen::VectorXd> qs = randomConfigurations(n, 3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(checkCollisions(world, robot, qs));
  }
  state.SetLabel("corridor 200x200, " + std::to_string(n) + " configs x " +
                 std::to_string(spheres) + " spheres (incl. index build)");
}
BENCHMARK(BM_CheckCollisions)
    ->Args({5000, 1})
    ->Args({5000, 3})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

// Worst case for the search: nothing within the cap, so every query walks the full window.
void BM_CheckCollisionsEmptyWorld(benchmark::State& state) {
  const World world = makeWorld(OccupancyGrid(Eigen::Vector2d::Zero(), 0.05, 200, 200));
  const RobotModel robot(RobotType::kCar, {BodySphere{0.2, {-0.3, 0}}, BodySphere{0.2, {0, 0}},
                                           BodySphere{0.2, {0.3, 0}}});
  const std::vector<Eigen::VectorXd> qs = randomConfigurations(5000, 3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(checkCollisions(world, robot, qs));
  }
  state.SetLabel("empty 200x200, 5000 configs x 3 spheres");
}
BENCHMARK(BM_CheckCollisionsEmptyWorld)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace riskplan
