// Scale benchmarks on synthetic warehouses (tools/include/drl/sim/synthetic_warehouse.hpp):
// halls 20, 50, 100 and 200 m wide (half as deep, 5 cm cells; DRL_BENCH_WAREHOUSE_WIDTHS
// overrides the list, e.g. "20,200"; DRL_BENCH_WAREHOUSE_PLACES the 60 places per hall), and the
// simulator's 12 x 8 m room as the small reference.
//
//   BM_Warehouse_Tracking/<width>   one tracking update from a pose 5 cm / 1 deg off (the
//                                   Localizer's whole update: preprocessing, ICP, validation),
//                                   over the places where tracking holds (`constrained`: their
//                                   share; elsewhere the scan does not fix the pose along an
//                                   aisle and the update is rejected)
//   BM_Warehouse_Global/<width>     one update without a pose: branch and bound over the whole
//                                   hall, refinement of the hypotheses, validation, ranking
//   BM_Warehouse_Search/<width>/rotation_groups:<g>
//                                   the branch-and-bound search alone (every heading, the whole
//                                   hall), with rotation groups of 2^g (the default) and without
//                                   (g = 0, Cartographer's one root per rotation): the same
//                                   best score, the nodes scored and the time
//
// Scans: 360 deg, 0.25 deg, 30 m, 1 cm noise, taken at random places at least 0.5 m from any
// obstacle, at random headings, with the robot standing still (no de-skewing involved).
// Each place's scan is laid on the map at its twin poses (the same spot one block and/or one
// aisle away, drl::sim::twinFitDifference) and at every distinct rival the global stage
// reported (farther than 0.5 m / 10 deg from the truth; not timed). By the smallest share of
// its points that miss the map there (drl::sim::offMapShare, 5 cm), a place is
//   twin        below 5 %: no scan tells the two places apart, the right answer is "ambiguous"
//               (the shelf-row twins, and places along a featureless stretch of corridor);
//   unique      from 20 %: the localizer wants its best pose to score 1.2 times any rival's
//               (hypothesis_ranking), and this is where it has to find the pose;
//   near twin   in between: either answer is right, as long as no wrong pose is accepted.
// Counters per kind: success / wrong (accepted within / beyond 10 cm, 3 deg) and ambiguous
// (reported ambiguous, no pose accepted), as shares of that kind's places. Before the
// benchmarks each hall prints its size, occupied cells, the map preparation's time and the
// search structure's memory. Single thread, wall time, median of 3 repetitions.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <drl/global/branch_and_bound_2d.hpp>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/pipeline/planar_pipeline_config.hpp>
#include <drl/sim/laser_simulator.hpp>
#include <drl/sim/synthetic_map.hpp>
#include <drl/sim/synthetic_warehouse.hpp>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bench_support.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using Localizer = drl::PlanarLocalizer<drl::PointToLine, drl::PointToPoint, drl::BranchAndBound2D>;

struct Place {
  drl::PointCloud cloud;  // the scan in the base frame
  drl::Pose3 truth;
  double twin_difference = 1.0;  // drl::sim::twinFitDifference (1 in the room: no twins)
};

enum Kind { Unique, NearTwin, Twin };
Kind kindOf(double difference) {
  return difference < 0.05 ? Twin : difference < 0.2 ? NearTwin : Unique;
}

struct Hall {
  std::string name;
  drl::OccupancyGrid grid;
  std::unique_ptr<drl::sim::RayCaster> caster;
  std::vector<Place> places;
  std::shared_ptr<Localizer> localizer;
};

/// Random places in `bounds` (x0, y0, x1, y1) on clear floor, their scans and how far each is
/// from fitting a twin pose as well (`twin_difference(scan, pose)`).
template <class TwinDifference>
std::vector<Place> samplePlaces(const drl::OccupancyGrid& g, const Eigen::Vector4d& bounds,
                                int count, TwinDifference twin_difference, std::uint64_t seed) {
  const drl::sim::LaserModel m = drl::sim::warehouseLaser();
  const drl::sim::RayCaster caster(g);
  std::mt19937_64 rng(seed);
  std::vector<Place> places;
  for (const drl::Pose2& pose :
       drl::sim::randomClearPoses(g, bounds[0], bounds[1], bounds[2], bounds[3], count, seed)) {
    Place place;
    place.cloud = drl::sim::stationaryScanCloud(caster, pose, m, rng);
    place.twin_difference = twin_difference(place.cloud, pose);
    place.truth = drl::toPose3(pose);
    places.push_back(std::move(place));
  }
  return places;
}

bool near(const drl::Pose3& a, const drl::Pose3& b) {
  const drl::Pose3 d = a.inverse(Eigen::Isometry) * b;
  return d.translation().norm() <= 0.10 && drl::rotationAngle(d.linear()) <= drl::radians(3.0);
}

std::shared_ptr<Localizer> prepare(Hall& hall, const drl::PlanarPipelineConfig& cfg) {
  const auto t0 = Clock::now();
  auto loc = std::make_shared<Localizer>(drl::makePlanarLocalizer<Localizer>(hall.grid, cfg));
  const double t = std::chrono::duration<double>(Clock::now() - t0).count();
  std::size_t kinds[3] = {0, 0, 0};
  for (const Place& p : hall.places) ++kinds[kindOf(p.twin_difference)];
  std::printf(
      "%s: %d x %d cells, %zu occupied, map preparation %.0f ms (lookup grid %.1f MiB), "
      "%zu places (%zu unique, %zu near twins, %zu twins before the rivals found)\n",
      hall.name.c_str(), hall.grid.width, hall.grid.height, hall.grid.occupiedCount(), t * 1e3,
      static_cast<double>(loc->map().search.memoryBytes()) / (1 << 20), hall.places.size(),
      kinds[Unique], kinds[NearTwin], kinds[Twin]);
  return loc;
}

/// One tracking update from a pose 5 cm / 1 deg off the truth.
drl::UpdateReport trackFromOffset(Localizer& loc, const Place& p, double& stamp) {
  const drl::Pose3 offset = drl::toPose3(drl::makePose2(0.04, -0.03, drl::radians(1.0)));
  loc.setPose(p.truth * offset, stamp += 1.0);
  return loc.update(p.cloud, drl::Pose3::Identity(), stamp += 1.0);
}

/// Timed over the places where tracking holds (found in an untimed pass first): in a long
/// aisle or along one rack face, where the scan does not fix the position along it, the
/// registration runs to its limit and the pose is rejected (counted as `constrained` < 1).
void registerTracking(const Hall& hall) {
  auto tracked = std::make_shared<std::vector<const Place*>>();
  double stamp = 0.0;
  for (const Place& p : hall.places) {
    const drl::UpdateReport r = trackFromOffset(*hall.localizer, p, stamp);
    if (r.accepted() && near(r.pose, p.truth)) tracked->push_back(&p);
  }
  if (tracked->empty()) return;
  const double constrained =
      static_cast<double>(tracked->size()) / static_cast<double>(hall.places.size());
  const std::string name = "BM_Warehouse_Tracking/" + hall.name;
  benchmark::RegisterBenchmark(name.c_str(),
                               [&hall, tracked, constrained](benchmark::State& state) {
                                 double stamp = 1e6, success = 0.0;
                                 std::size_t k = 0;
                                 for (auto _ : state) {
                                   const Place& p = *(*tracked)[k];
                                   const drl::UpdateReport r =
                                       trackFromOffset(*hall.localizer, p, stamp);
                                   if (r.accepted() && near(r.pose, p.truth)) success += 1.0;
                                   if (++k == tracked->size()) k = 0;
                                 }
                                 using C = benchmark::Counter;
                                 state.counters["success"] = C(success, C::kAvgIterations);
                                 state.counters["constrained"] = constrained;
                               })
      ->Iterations(static_cast<benchmark::IterationCount>(tracked->size()))
      ->Repetitions(3)
      ->ReportAggregatesOnly(true)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
}

void registerGlobal(const Hall& hall) {
  const std::string name = "BM_Warehouse_Global/" + hall.name;
  benchmark::RegisterBenchmark(
      name.c_str(),
      [&hall](benchmark::State& state) {
        double stamp = 0.0;
        // Per kind (Place::Kind): places, accepted right, accepted wrong, ambiguous.
        double places[3] = {}, success[3] = {}, wrong[3] = {}, ambiguous[3] = {};
        std::size_t k = 0;
        for (auto _ : state) {
          const Place& p = hall.places[k];
          hall.localizer->clearPose();
          const drl::UpdateReport r =
              hall.localizer->update(p.cloud, drl::Pose3::Identity(), stamp += 1.0);
          // The rivals the search found count as twins too when their scans match this one:
          // the place's kind is the smallest difference to any of them (untimed).
          state.PauseTiming();
          double difference = p.twin_difference;
          for (std::uint32_t h = 0; h < r.global.reported; ++h) {
            const drl::Pose3& rival = r.global.hypotheses[h].pose;
            const drl::Pose3 d = p.truth.inverse(Eigen::Isometry) * rival;
            if (d.translation().norm() < 0.5 && drl::rotationAngle(d.linear()) < drl::radians(10.0))
              continue;
            difference = std::min(difference,
                                  drl::sim::offMapShare(hall.grid, p.cloud, drl::toPose2(rival)));
          }
          state.ResumeTiming();
          const int kind = kindOf(difference);
          places[kind] += 1;
          if (r.accepted()) {
            (near(r.pose, p.truth) ? success : wrong)[kind] += 1;
          } else if (r.ambiguous()) {
            ambiguous[kind] += 1;
          }
          if (++k == hall.places.size()) k = 0;
        }
        const char* names[3] = {"unique", "near_twin", "twin"};
        for (int kind = 0; kind < 3; ++kind) {
          if (places[kind] == 0) continue;
          const std::string n = names[kind];
          state.counters[n + "_success"] = success[kind] / places[kind];
          state.counters[n + "_wrong"] = wrong[kind] / places[kind];
          state.counters[n + "_ambiguous"] = ambiguous[kind] / places[kind];
        }
      })
      ->Iterations(static_cast<benchmark::IterationCount>(hall.places.size()))
      ->Repetitions(3)
      ->ReportAggregatesOnly(true)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
}

/// The branch-and-bound search alone over the places' scans (their x, y): the default
/// parameters (those of the Localizer here) with rotation groups of up to 2^groups rotations.
void registerSearch(const Hall& hall, int groups) {
  drl::BranchAndBoundConfig c;
  c.rotation_group_levels = groups;
  auto search = std::make_shared<drl::BranchAndBound2D>(c);
  search->prepare(hall.localizer->map());
  auto scans = std::make_shared<std::vector<std::vector<Eigen::Vector2f>>>();
  for (const Place& p : hall.places) {
    auto& points = scans->emplace_back();
    for (const Eigen::Vector3f& q : p.cloud.points) points.push_back(q.head<2>());
  }
  const std::string name =
      "BM_Warehouse_Search/" + hall.name + "/rotation_groups:" + std::to_string(groups);
  benchmark::RegisterBenchmark(
      name.c_str(),
      [search, scans, &hall](benchmark::State& state) {
        double nodes = 0.0, found = 0.0;
        std::size_t k = 0;
        for (auto _ : state) {
          const drl::BranchAndBoundResult r = search->search((*scans)[k]);
          nodes += static_cast<double>(r.nodes_scored);
          found +=
              !r.hypotheses.empty() &&
              (r.hypotheses[0].pose.translation() - hall.places[k].truth.translation()).norm() <
                  0.15;
          if (++k == scans->size()) k = 0;
        }
        using C = benchmark::Counter;
        state.counters["nodes"] = C(nodes, C::kAvgIterations);
        state.counters["best_is_truth"] = C(found, C::kAvgIterations);
      })
      ->Iterations(static_cast<benchmark::IterationCount>(scans->size()))
      ->Repetitions(3)
      ->ReportAggregatesOnly(true)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
}

std::vector<double> hallWidths() {
  std::vector<double> widths{20.0, 50.0, 100.0, 200.0};
  if (const char* env = std::getenv("DRL_BENCH_WAREHOUSE_WIDTHS")) {
    widths.clear();
    std::stringstream s(env);
    for (std::string item; std::getline(s, item, ',');) widths.push_back(std::stod(item));
  }
  return widths;
}

}  // namespace

int main(int argc, char** argv) {
  return drl::bench::benchmarkMain("bench_warehouse", argc, argv, [&] {
    drl::PlanarPipelineConfig cfg;
    cfg.tracking.icp.max_time = 1e9;  // the same work on every run, whatever the load
    cfg.recovery.icp.max_time = 1e9;
    const int kPlaces = std::getenv("DRL_BENCH_WAREHOUSE_PLACES")
                            ? std::max(1, std::atoi(std::getenv("DRL_BENCH_WAREHOUSE_PLACES")))
                            : 60;
    std::vector<std::unique_ptr<Hall>> halls;
    {
      auto room = std::make_unique<Hall>();
      room->name = "room_12m";
      room->grid = drl::sim::makeSyntheticRoom(0.05);
      room->places = samplePlaces(
          room->grid,
          Eigen::Vector4d(0.0, 0.0, drl::sim::SyntheticRoom::kWidth,
                          drl::sim::SyntheticRoom::kHeight),
          kPlaces, [](const auto&...) { return 1.0; }, 1);
      halls.push_back(std::move(room));
    }
    for (double width : hallWidths()) {
      const drl::sim::WarehouseLayout layout = drl::sim::WarehouseLayout::ofWidth(width);
      const drl::sim::WarehousePlan plan = drl::sim::planWarehouse(layout);
      auto hall = std::make_unique<Hall>();
      hall->name = "warehouse_" + std::to_string(static_cast<int>(width)) + "m";
      hall->grid = drl::sim::makeSyntheticWarehouse(layout);
      hall->places = samplePlaces(
          hall->grid, Eigen::Vector4d(0.0, 0.0, layout.width, layout.depth), kPlaces,
          [&](const drl::PointCloud& scan, const drl::Pose2& pose) {
            return drl::sim::twinFitDifference(hall->grid, plan, scan, pose);
          },
          2);
      halls.push_back(std::move(hall));
    }
    for (auto& hall : halls) {
      hall->caster = std::make_unique<drl::sim::RayCaster>(hall->grid);
      hall->localizer = prepare(*hall, cfg);
      registerTracking(*hall);
      registerGlobal(*hall);
      for (const int groups : {drl::BranchAndBoundConfig{}.rotation_group_levels, 0})
        registerSearch(*hall, groups);
    }
    drl::bench::runRegistered();
  });
}
