// 6 DoF benchmarks on simulated full Kinect frames (640 x 480, ~200 000 valid points) of the ASL
// arena map: every stage of drl's ready-made SpatialLocalizer on its own (preprocessing,
// registration, validation), its whole update from the raw depth cloud to a validated pose,
// and PCL doing the same jobs on the same data: pcl::VoxelGrid alone on the raw frame, PCL
// point-to-plane ICP (IterativeClosestPointWithNormals) and PCL GICP from the same guesses on
// the same preprocessed points (through drl's PCL policies, whose targets are prepared once).
//
// Set-up (untimed): the map is loaded and its voxel hash built once; 30 frames of the
// free-fly path (every 10th frame of the 300-frame test sequence, same seeds) are rendered in
// memory; each frame's guess is the ground truth of the frame before it (1/30 s earlier, what a
// tracking update starts from at 30 Hz without odometry), its preprocessed points come from
// drl's preprocessor. Each timed iteration handles one frame, cycling through them; wall
// clock, single thread. Counters: points in, registration iterations, and the translation
// error of the result (mm) against the ground truth.
//
//   build-rel/benchmarks/bench_spatial_update [--benchmark_filter=...]
// Preload ../shared/tools/gomp_inline_shim.so to see PCL without FLANN's per-query OpenMP cost.

// clang-format off
#include "pcl_registration_warnings.hpp"  // first: PCL's registration templates are used here
#include "drl/adapters/pcl_gicp.hpp"  // next: see its note on GCC warnings
#include "drl/adapters/pcl_icp_point_to_plane.hpp"
// clang-format on

#include <benchmark/benchmark.h>
#include <pcl/filters/voxel_grid.h>

#include <cstdio>
#include <drl/adapters/pcl_io.hpp>
#include <drl/pipeline/spatial_localizer.hpp>
#include <drl/sim/camera_trajectory.hpp>
#include <drl/sim/depth_camera.hpp>
#include <drl/sim/random.hpp>
#include <drl/sim/surfel_map.hpp>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "pcl_baseline_config.hpp"

namespace {

using Map = drl::SpatialMap<drl::VoxelHash3>;
using Localizer = drl::SpatialLocalizer<>;

struct Frame {
  drl::PointCloud cloud;                    // optical frame, as the camera gives it
  pcl::PointCloud<pcl::PointXYZ>::Ptr pcl;  // the same points in camera_link, for VoxelGrid
  std::vector<Eigen::Vector3f> points;      // drl's preprocessed points (camera_link)
  drl::Pose3 truth, guess;
};

struct Fixture {
  drl::SpatialPipelineConfig cfg;
  std::unique_ptr<Localizer> loc;
  std::vector<Frame> frames;
  drl::PclIcpPointToPlane pcl_icp;
  drl::PclGicp pcl_gicp;
};
Fixture* g = nullptr;

double errorMm(const drl::Pose3& a, const drl::Pose3& b) {
  return (a.translation() - b.translation()).norm() * 1e3;
}

template <class Body>
void loop(benchmark::State& state, Body body) {
  std::size_t k = 0;
  double points = 0, iterations = 0, err = 0;
  for (auto _ : state) {
    const auto [p, it, e] = body(g->frames[k]);
    points += static_cast<double>(p);
    iterations += it;
    err += e;
    if (++k == g->frames.size()) k = 0;
  }
  using C = benchmark::Counter;
  state.counters["points"] = C(points, C::kAvgIterations);
  if (iterations > 0) state.counters["iterations"] = C(iterations, C::kAvgIterations);
  if (err > 0) state.counters["err_mm"] = C(err, C::kAvgIterations);
}

struct Work {
  std::size_t points;
  double iterations;
  double err_mm;
};

void BM_Preprocessing_drl(benchmark::State& s) {
  std::vector<Eigen::Vector3f> out;
  loop(s, [&](const Frame& f) {
    g->loc->preprocess.apply(f.cloud, out);
    benchmark::DoNotOptimize(out.data());
    return Work{f.cloud.size(), 0, 0};
  });
}

void BM_VoxelGrid_PCL(benchmark::State& s) {
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  const float leaf = g->cfg.preprocessing.voxel_size;
  vg.setLeafSize(leaf, leaf, leaf);
  pcl::PointCloud<pcl::PointXYZ> out;
  loop(s, [&](const Frame& f) {
    vg.setInputCloud(f.pcl);
    vg.filter(out);
    benchmark::DoNotOptimize(out.data());
    return Work{f.pcl->size(), 0, 0};
  });
}

void BM_Registration_drl(benchmark::State& s) {
  loop(s, [&](const Frame& f) {
    const auto r = g->loc->tracking.align(g->loc->map(), f.points, f.guess);
    return Work{f.points.size(), static_cast<double>(r.iterations), errorMm(r.pose, f.truth)};
  });
}

void BM_Registration_PCL_ICP_PointToPlane(benchmark::State& s) {
  loop(s, [&](const Frame& f) {
    const auto r = g->pcl_icp.align(g->loc->map(), f.points, f.guess);
    return Work{f.points.size(), static_cast<double>(r.iterations), errorMm(r.pose, f.truth)};
  });
}

void BM_Registration_PCL_GICP(benchmark::State& s) {
  loop(s, [&](const Frame& f) {
    const auto r = g->pcl_gicp.align(g->loc->map(), f.points, f.guess);
    return Work{f.points.size(), static_cast<double>(r.iterations), errorMm(r.pose, f.truth)};
  });
}

void BM_Validation_drl(benchmark::State& s) {
  // Validation of the registered pose (as the Localizer validates it).
  std::vector<drl::RegistrationResult> results;
  for (const Frame& f : g->frames)
    results.push_back(g->loc->tracking.align(g->loc->map(), f.points, f.guess));
  std::size_t k = 0;
  loop(s, [&](const Frame& f) {
    const auto v = g->loc->validator.validate(g->cfg.localizer.tracking_validation, results[k],
                                              g->loc->map(), f.points, f.guess, f.guess);
    benchmark::DoNotOptimize(v);
    if (++k == results.size()) k = 0;
    return Work{f.points.size(), 0, 0};
  });
}

void BM_WholeUpdate_drl(benchmark::State& s) {
  loop(s, [&](const Frame& f) {
    g->loc->setPose(f.guess, 0.0);  // the state a tracking update starts from
    const auto r = g->loc->update(f.cloud, drl::Pose3::Identity(), 1.0 / 30.0);
    return Work{f.cloud.size(), static_cast<double>(r.registration.iterations),
                errorMm(r.pose, f.truth)};
  });
}

}  // namespace

int main(int argc, char** argv) {
  return drl::bench::benchmarkMain("bench_spatial_update", argc, argv, [&] {
    const std::string ply =
        std::string(DRL_SHARED_DIR) + "/datasets/asl_arena/flying_arena_map.ply";
    if (!std::filesystem::exists(ply)) {
      std::printf("bench_spatial_update: %s not found, nothing to run\n", ply.c_str());
      return;
    }
    auto fixture = std::make_unique<Fixture>();
    Fixture& f = *fixture;
    g = fixture.get();
    const drl::PointCloud cloud = drl::loadPointCloudFile(ply);
    const drl::sim::SurfelMap surfels = drl::sim::SurfelMap::fromCloud(cloud);
    f.loc = std::make_unique<Localizer>(drl::makeSpatialLocalizer<Localizer>(cloud, f.cfg));
    const drl::Pose3 optical = drl::sim::opticalFromLink();
    f.loc->preprocess.setSensorPose(optical);
    const drl::Icp3Config& t = f.cfg.tracking.icp;
    f.pcl_icp = drl::PclIcpPointToPlane(drl::examples::pclConfigFrom<drl::PclIcpConfig>(t));
    f.pcl_gicp = drl::PclGicp(drl::examples::pclConfigFrom<drl::PclGicpConfig>(t));
    f.pcl_icp.prepare(f.loc->map());
    f.pcl_gicp.prepare(f.loc->map());

    drl::sim::CameraTrajectoryOptions o;
    const drl::sim::CameraTrajectory path(o, surfels.min.cast<double>(),
                                          surfels.max.cast<double>());
    drl::sim::DepthCamera camera(drl::sim::DepthCameraModel::kinect());
    double mean_points = 0;
    for (int k = 10; k < 300; k += 10) {
      Frame fr;
      fr.truth = path.pose(k / 30.0);
      fr.guess = path.pose((k - 1) / 30.0);
      auto rng = drl::sim::makeRng(1, static_cast<std::uint64_t>(k) + 1);
      camera.capture(surfels, fr.truth * optical, rng, fr.cloud);
      fr.pcl.reset(new pcl::PointCloud<pcl::PointXYZ>);
      for (const auto& p : fr.cloud.points) {
        const Eigen::Vector3f q = (optical * p.cast<double>()).cast<float>();
        fr.pcl->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
      }
      f.loc->preprocess.apply(fr.cloud, fr.points);
      mean_points += static_cast<double>(fr.cloud.size());
      f.frames.push_back(std::move(fr));
    }
    std::printf("%zu free-fly frames, %.0f points per frame on average, %zu after preprocessing\n",
                f.frames.size(), mean_points / static_cast<double>(f.frames.size()),
                f.frames.front().points.size());
    for (auto [name, fn] :
         {std::pair{"BM_Preprocessing_drl", &BM_Preprocessing_drl},
          std::pair{"BM_VoxelGrid_PCL", &BM_VoxelGrid_PCL},
          std::pair{"BM_Registration_drl", &BM_Registration_drl},
          std::pair{"BM_Registration_PCL_ICP_PointToPlane", &BM_Registration_PCL_ICP_PointToPlane},
          std::pair{"BM_Registration_PCL_GICP", &BM_Registration_PCL_GICP},
          std::pair{"BM_Validation_drl", &BM_Validation_drl},
          std::pair{"BM_WholeUpdate_drl", &BM_WholeUpdate_drl}}) {
      benchmark::RegisterBenchmark(name, fn)
          ->Repetitions(5)
          ->ReportAggregatesOnly(true)
          ->UseRealTime()
          ->MinTime(0.5)
          ->Unit(benchmark::kMicrosecond);
    }
    drl::bench::runRegistered();
  });
}
