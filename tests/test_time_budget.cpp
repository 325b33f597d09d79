// The update time budget (preprocessing.max_update_time, drl/pipeline/update_time_budget.hpp):
// against simulated update times with scatter, the sample size settles where the budget holds
// at the 95th percentile, follows a machine that gets twice as slow, and stays within
// [min_points, max_points]; in the Localizer the report carries the chosen size, the
// preprocessor samples no more, and the parameter files read and check the keys. Update times
// here are simulated or extreme (a budget no machine meets, one every machine meets): no test
// depends on this machine's speed.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <drl/adapters/yaml_config.hpp>
#include <drl/adapters/yaml_spatial_config.hpp>
#include <drl/compiled/configured_planar_localizers.hpp>
#include <drl/pipeline/planar_preprocessor.hpp>
#include <drl/pipeline/update_time_budget.hpp>
#include <drl/replay/scan_replay.hpp>
#include <drl/sim/dataset_simulator.hpp>
#include <drl/sim/synthetic_map.hpp>
#include <drl/sim/trajectory_generator.hpp>
#include <random>
#include <vector>

#include "test_support.hpp"

namespace test_time_budget {

namespace {

/// What the Localizer asks of a preprocessor before it applies a time budget.
template <class P>
concept BudgetAdaptable = requires(P& p, std::size_t n) {
  p.setMaxPoints(n);
};

/// An update costing `fixed` s plus `per_point` s per sampled point, times a log-normal
/// scatter (sigma 0.25: the p95 is 1.5 times the median, as drl's updates on the Jarvis bag).
struct SimulatedMachine {
  double fixed = 20e-6, per_point = 0.2e-6;
  std::mt19937_64 rng{7};
  std::lognormal_distribution<double> scatter{0.0, 0.25};
  double update(std::uint32_t points) {
    return (fixed + per_point * static_cast<double>(points)) * scatter(rng);
  }
};

struct Run {
  double over_fraction = 0.0;  // updates over the budget
  double mean_points = 0.0;
  std::uint32_t min_points = UINT32_MAX, max_points = 0;
};

Run simulate(drl::UpdateTimeBudget& b, const drl::UpdateTimeBudgetConfig& c, SimulatedMachine& m,
             std::uint32_t max_points, int updates) {
  Run r;
  int over = 0;
  double sum = 0.0;
  for (int k = 0; k < updates; ++k) {
    const std::uint32_t n = b.points(c, max_points);
    r.min_points = std::min(r.min_points, n);
    r.max_points = std::max(r.max_points, n);
    sum += n;
    const double t = m.update(n);
    if (t > c.max_update_time) ++over;
    b.observe(c, t, n);
  }
  r.over_fraction = static_cast<double>(over) / updates;
  r.mean_points = sum / updates;
  return r;
}

}  // namespace

TEST_CASE("time budget: the sample settles where the budget holds at the 95th percentile") {
  drl::UpdateTimeBudgetConfig c;
  c.max_update_time = 100e-6;  // room for (100 / 1.5 - 20) / 0.2 = 233 points at the p95
  drl::UpdateTimeBudget budget;
  SimulatedMachine machine;
  simulate(budget, c, machine, 500, 200);  // settling
  const Run settled = simulate(budget, c, machine, 500, 4000);
  INFO("over the budget: " << settled.over_fraction << ", mean points " << settled.mean_points);
  CHECK(settled.over_fraction <= 0.065);
  CHECK(settled.over_fraction >= 0.02);  // not needlessly small: the points buy accuracy
  CHECK(settled.mean_points >= 150);
  CHECK(settled.mean_points <= 260);
  CHECK(settled.min_points >= c.min_points);
  CHECK(settled.max_points <= 500);

  // The machine gets twice as slow (another process on the core): the budget holds again
  // within a few dozen updates, with about half the points.
  machine.fixed *= 2;
  machine.per_point *= 2;
  simulate(budget, c, machine, 500, 50);
  const Run slow = simulate(budget, c, machine, 500, 4000);
  INFO("slow machine: over " << slow.over_fraction << ", mean points " << slow.mean_points);
  CHECK(slow.over_fraction <= 0.065);
  CHECK(slow.mean_points < 0.6 * settled.mean_points);
}

TEST_CASE("time budget: an ample budget keeps max_points, an impossible one min_points") {
  SimulatedMachine machine;
  drl::UpdateTimeBudgetConfig c;
  c.max_update_time = 1.0;
  drl::UpdateTimeBudget ample;
  const Run a = simulate(ample, c, machine, 500, 500);
  CHECK(a.min_points == 500);
  CHECK(a.over_fraction == 0.0);
  c.max_update_time = 10e-6;  // below the fixed cost
  c.min_points = 40;
  drl::UpdateTimeBudget impossible;
  simulate(impossible, c, machine, 500, 100);
  const Run i = simulate(impossible, c, machine, 500, 100);
  CHECK(i.max_points == 40);
  CHECK(i.min_points == 40);
  CHECK(impossible.points(c, 30) == 30);  // never more than max_points
  // Nothing observed yet: the configured sample.
  CHECK(drl::UpdateTimeBudget{}.points(c, 500) == 500);
}

TEST_CASE("time budget: the Localizer samples what the budget chose and reports it") {
  const drl::OccupancyGrid grid = drl::sim::makeSyntheticRoom(0.05);
  drl::sim::SimulationConfig sim;
  sim.duration = 3.0;
  const drl::sim::TrajectoryGenerator motion(drl::sim::circleCurve(1.0),
                                             drl::makePose2(3.2, 4.0, 0.0), drl::sim::SpeedLimits{},
                                             sim.duration);
  const drl::Dataset data = drl::sim::simulateDataset(grid, drl::sim::motionOf(motion), sim);
  drl::ScanAssemblyConfig ac;
  ac.target_frame = "base_footprint";
  ac.fixed_frame = "odom";
  drl::ScanReplay replay(data, {"/scan"}, ac);

  const auto run = [&](double budget) {
    drl::PlanarPipelineConfig c;
    c.global.method = drl::PlanarGlobalMethod::None;
    c.localizer.time_budget.max_update_time = budget;
    c.localizer.time_budget.min_points = 60;
    drl::RuntimePlanarLocalizer localizer(grid, c);
    localizer.visit(
        [&](auto& l) { l.setPose(drl::toPose3(motion.startPose()), replay.scan(0).stamp); });
    std::vector<drl::UpdateReport> reports;
    for (std::size_t k = 0; k < replay.size(); ++k) {
      const auto in = replay.inputIfCovered(k);
      if (!in) continue;
      localizer.visit(
          [&](auto& l) { reports.push_back(l.update(*in->cloud, in->odometry, in->stamp)); });
    }
    return reports;
  };
  // A budget no machine meets (1 ns): halved each update down to min_points; all accepted.
  const auto tight = run(1e-9);
  REQUIRE(tight.size() >= 20);
  CHECK(tight.front().point_budget == 500);
  for (std::size_t k = 5; k < tight.size(); ++k) {
    CHECK(tight[k].point_budget == 60);
    CHECK(tight[k].points_filtered <= 60);
    CHECK(tight[k].accepted());
  }
  // A budget every machine meets (10 s): the configured 500 throughout.
  for (const auto& r : run(10.0)) CHECK(r.point_budget == 500);
  // No budget: nothing chosen.
  for (const auto& r : run(0.0)) CHECK(r.point_budget == 0);
  // A preprocessor whose chain does not sample has no size to adapt: the Localizer refuses a
  // budget for it rather than pretending to hold it.
  STATIC_REQUIRE(BudgetAdaptable<drl::PlanarPreprocessor<>>);
  using Unsampled = drl::PlanarPreprocessor<drl::FilterChain<Eigen::Vector2f, drl::RangeFilter>>;
  STATIC_REQUIRE_FALSE(BudgetAdaptable<Unsampled>);
}

TEST_CASE("time budget: the parameter files read max_update_time and min_points, and check them") {
  const auto dir = drl::test::scratchDir("time_budget");
  const auto write = [&](const std::string& name, const std::string& text) {
    const std::string path = (dir / name).string();
    std::ofstream(path) << text;
    return path;
  };
  drl::PlanarPipelineConfig planar;
  drl::loadPlanarConfig(
      write("ok.yaml", "preprocessing:\n  max_update_time: 0.0002\n  min_points: 80\n"), planar);
  CHECK(planar.localizer.time_budget.max_update_time == 0.0002);
  CHECK(planar.localizer.time_budget.min_points == 80);
  drl::SpatialPipelineConfig spatial;
  drl::loadSpatialConfig(write("ok3.yaml", "preprocessing:\n  max_update_time: 0.002\n"), spatial);
  CHECK(spatial.localizer.time_budget.max_update_time == 0.002);
  CHECK_THROWS_WITH(
      drl::loadPlanarConfig(write("neg.yaml", "preprocessing:\n  max_update_time: -1\n"), planar),
      Catch::Contains("neg.yaml") && Catch::Contains("max_update_time"));
  CHECK_THROWS_WITH(
      drl::loadSpatialConfig(write("zero.yaml", "preprocessing:\n  min_points: 0\n"), spatial),
      Catch::Contains("zero.yaml") && Catch::Contains("min_points"));
  CHECK(planar.localizer.time_budget.max_update_time == 0.0002);  // unchanged by the failures
}

}  // namespace test_time_budget
