// 3 DoF benchmarks on the real Jarvis recording (204 navigation scans of 1440 beams, 10 mm
// map): every drl stage on its own, drl's whole update from raw scan to validated pose, and
// plain PCL (IterativeClosestPoint + TransformationEstimation2D + its FLANN kd-tree) doing the
// same job from the same guesses. What is measured and the figures: docs/benchmarks.md.
//
// Everything that is not part of one update (dataset, transform buffer, maps, PCL's target
// cloud and kd-tree, and per scan: the assembled cloud, the preprocessed points, the odometry
// and the guess) is prepared before timing. The guesses come from one replay of drl's
// localizer over the sequence: guess_k = accepted pose_{k-1} moved by the odometry delta,
// exactly what the running pipeline starts from; drl and PCL get the same ones.
//
// Each timed iteration handles one scan, cycling through all of them; the iteration count is
// a whole number of passes over the sequence (so every scan weighs the same), chosen from an
// untimed calibration pass to last about DRL_BENCH_SECONDS (default 0.5) per repetition.
// Times are wall-clock (UseRealTime), single thread, median of 5 repetitions.
//
// PCL's FLANN kd-tree opens an OpenMP parallel region per query; run once more with
// LD_PRELOAD=gomp_inline_shim.so (../shared/tools) to see PCL without that cost
// (scripts/run_benchmarks.sh does both).

// clang-format off
#include "pcl_registration_warnings.hpp"  // first: PCL's registration templates are used here
// clang-format on
#include <benchmark/benchmark.h>
#include <pcl/filters/random_sample.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_2D.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/pipeline/planar_pipeline_config.hpp>
#include <drl/search/kdtree.hpp>
#include <drl/sensors/scan_assembler.hpp>
#include <drl/validation/euclidean_validator.hpp>
#include <functional>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "bench_support.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using Localizer = drl::PlanarLocalizer<drl::PointToLine, drl::PointToPoint>;
using PclPoint = pcl::PointXYZ;
using PclCloud = pcl::PointCloud<PclPoint>;
/// PCL's ICP, only extended to read the iteration count of the last align().
struct PclIcp : pcl::IterativeClosestPoint<PclPoint, PclPoint> {
  int iterations() const { return nr_iterations_; }
};

/// One navigation scan and everything precomputed for it.
struct ScanCase {
  const drl::LaserScan* scan = nullptr;
  double stamp = 0.0;
  drl::Pose3 odom = drl::Pose3::Identity();      // base in odom at the stamp
  drl::Pose3 guess = drl::Pose3::Identity();     // report.guess of the warm-up replay
  drl::Pose3 drl_pose = drl::Pose3::Identity();  // pose of the warm-up replay
  drl::Status status = drl::Status::NotInitialized;
  drl::PointCloud cloud;                // de-skewed, base frame
  std::vector<Eigen::Vector2f> points;  // after drl's preprocessing (what ICP got)
  drl::RegistrationResult tracking;     // point-to-line, lookup grid, from the guess
};

/// PCL's whole update, as a PCL user writes it: a target cloud and kd-tree built once, then per
/// scan setInputSource + align from the guess, then a PCL-side validation (nearest neighbour
/// of every aligned point, inliers within the same 5 cm as drl's validator).
struct PclPipeline {
  PclCloud::Ptr target{new PclCloud};
  pcl::search::KdTree<PclPoint>::Ptr tree{new pcl::search::KdTree<PclPoint>};
  PclIcp icp;
  PclCloud::Ptr source{new PclCloud};
  PclCloud::Ptr full{new PclCloud};
  PclCloud::Ptr voxelized{new PclCloud};
  PclCloud aligned;
  pcl::VoxelGrid<PclPoint> voxel;
  pcl::RandomSample<PclPoint> sample;
  pcl::Indices index{0};
  std::vector<float> sq_distance{0.0f};
  float inlier_distance = 0.05f;

  struct Result {
    Eigen::Matrix4f pose = Eigen::Matrix4f::Identity();
    bool converged = false;
    bool accepted = false;
    int iterations = 0;
    std::size_t points = 0;
    std::size_t inliers = 0;
  };

  /// `reuse_tree`: hand ICP the already built tree with force_no_recompute. Without it
  /// (PCL's default), ICP's correspondence estimation rebuilds the kd-tree on every align():
  /// IterativeClosestPoint::computeTransformation calls setInputTarget on it each time.
  PclPipeline(const std::vector<Eigen::Vector2f>& map_points, const drl::PlanarPipelineConfig& cfg,
              bool reuse_tree) {
    target->reserve(map_points.size());
    for (const auto& p : map_points) target->push_back(PclPoint(p.x(), p.y(), 0.0f));
    tree->setInputCloud(target);
    icp.setInputTarget(target);
    if (reuse_tree) icp.setSearchMethodTarget(tree, true);
    icp.setTransformationEstimation(
        pcl::make_shared<pcl::registration::TransformationEstimation2D<PclPoint, PclPoint>>());
    icp.setMaxCorrespondenceDistance(cfg.tracking.icp.max_correspondence_distance);
    icp.setMaximumIterations(cfg.tracking.icp.max_iterations);
    icp.setTransformationEpsilon(1e-8);  // squared translation step (1e-4 m), cos(angle) 1-1e-8
    // Euclidean fitness epsilon: PCL's default (off).
    const float leaf = cfg.preprocessing.voxel_size;
    voxel.setLeafSize(leaf, leaf, leaf);
    sample.setSample(cfg.preprocessing.max_points);
    sample.setSeed(static_cast<unsigned>(cfg.preprocessing.seed));
    inlier_distance = cfg.localizer.tracking_validation.inlier_distance;
  }

  static Eigen::Matrix4f toMatrix(const drl::Pose3& pose) {
    const drl::Pose2 p = drl::toPose2(pose);
    Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
    m.topLeftCorner<2, 2>() = p.linear().cast<float>();
    m.topRightCorner<2, 1>() = p.translation().cast<float>();
    return m;
  }

  Result registerAndValidate(const PclCloud::Ptr& in, const drl::Pose3& guess) {
    Result r;
    icp.setInputSource(in);
    icp.align(aligned, toMatrix(guess));
    r.pose = icp.getFinalTransformation();
    r.converged = icp.hasConverged();
    r.iterations = icp.iterations();
    r.points = aligned.size();
    const float d2 = inlier_distance * inlier_distance;
    for (const PclPoint& p : aligned) {
      if (tree->nearestKSearch(p, 1, index, sq_distance) == 1 && sq_distance[0] <= d2) ++r.inliers;
    }
    r.accepted = r.converged && r.points > 0 && 2 * r.inliers >= r.points;
    return r;
  }

  /// PCL on exactly the points drl's preprocessing produced for the scan.
  Result onPoints(const std::vector<Eigen::Vector2f>& points, const drl::Pose3& guess) {
    source->resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      (*source)[i] = PclPoint(points[i].x(), points[i].y(), 0.0f);
    return registerAndValidate(source, guess);
  }

  /// PCL doing its own preprocessing of the assembled cloud (projected on the plane, like drl):
  /// VoxelGrid then RandomSample.
  Result onCloud(const drl::PointCloud& cloud, const drl::Pose3& guess) {
    full->resize(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      (*full)[i] = PclPoint(cloud.points[i].x(), cloud.points[i].y(), 0.0f);
    }
    voxel.setInputCloud(full);
    voxel.filter(*voxelized);
    sample.setInputCloud(voxelized);
    sample.filter(*source);
    return registerAndValidate(source, guess);
  }
};

struct Fixture {
  drl::bench::JarvisScene scene;
  drl::PlanarPipelineConfig cfg;
  std::vector<ScanCase> cases;
  drl::FrameId odom_id = -1, base_id = -1;
  drl::PlanarMap<drl::LookupGrid2> grid_map;
  drl::PlanarMap<drl::KdTree2> kd_map;
};

Fixture* g = nullptr;

drl::ScanAssemblyConfig assemblyConfig(const drl::PlanarPipelineConfig& cfg) {
  drl::ScanAssemblyConfig ac = cfg.assembly;
  ac.target_frame = drl::bench::JarvisScene::kBaseFrame;
  ac.fixed_frame = drl::bench::JarvisScene::kOdomFrame;
  return ac;
}

/// Replays drl's localizer once over the sequence, like drl_localize, and keeps per scan what
/// the benchmarks start from.
void prepareCases(Fixture& f) {
  const auto& scans = f.scene.navScans();
  Localizer loc = drl::makePlanarLocalizer<Localizer>(f.scene.grid, f.cfg);
  loc.setPose(f.scene.initial_pose, drl::ScanAssembler::referenceTime(scans.front()));
  drl::ScanAssembler assembler(assemblyConfig(f.cfg));
  drl::Icp2<drl::PointToLine> icp(f.cfg.tracking.icp);
  std::size_t skipped = 0;
  for (const drl::LaserScan& scan : scans) {
    ScanCase c;
    c.scan = &scan;
    c.stamp = drl::ScanAssembler::referenceTime(scan);
    try {
      assembler.assemble(scan, f.scene.tf, c.cloud);
      c.odom = f.scene.tf.lookup(f.odom_id, f.base_id, c.stamp);
    } catch (const drl::TransformError&) {
      ++skipped;  // outside the odometry's time range (ends of the recording)
      continue;
    }
    const drl::UpdateReport r = loc.update(c.cloud, c.odom, c.stamp);
    c.guess = r.guess;
    c.drl_pose = r.pose;
    c.status = r.status;
    c.points = loc.filteredCloud();
    c.tracking = icp.align(f.grid_map, c.points, c.guess);
    f.cases.push_back(std::move(c));
  }
  int tracking = 0, recovered = 0, other = 0;
  for (const auto& c : f.cases) {
    tracking += c.status == drl::Status::Tracking;
    recovered += c.status == drl::Status::Recovered;
    other += c.status != drl::Status::Tracking && c.status != drl::Status::Recovered;
  }
  std::printf("Jarvis: %zu navigation scans (%zu skipped: no odometry), map %zu occupied cells\n",
              f.cases.size(), skipped, f.grid_map.points.size());
  std::printf("warm-up replay: tracking %d, recovered %d, rejected/lost %d\n", tracking, recovered,
              other);
}

double yawDiff(double a, double b) { return std::abs(drl::normalizeAngle(a - b)); }

struct Agreement {
  std::vector<double> dt, dyaw;
  double pcl_iterations = 0, drl_iterations = 0;
  int pcl_accepted = 0, pcl_converged = 0, drl_accepted = 0;
};

void printAgreement(const char* what, Agreement a) {
  auto stat = [](std::vector<double> v, double scale, const char* unit) {
    double sum = 0;
    for (double x : v) sum += x;
    std::sort(v.begin(), v.end());
    std::printf("mean %.2f, median %.2f, p95 %.2f, max %.2f %s",
                scale * sum / static_cast<double>(v.size()), scale * v[v.size() / 2],
                scale * v[std::min(v.size() - 1, v.size() * 95 / 100)], scale * v.back(), unit);
  };
  const auto n = static_cast<double>(a.dt.size());
  std::printf("pose agreement drl vs %s over %zu scans:\n  translation: ", what, a.dt.size());
  stat(a.dt, 1000.0, "mm");
  std::printf("\n  yaw:         ");
  stat(a.dyaw, 180.0 / M_PI, "deg");
  std::printf("\n  drl accepted %d; PCL converged %d, PCL converged with >= 50%% inliers %d\n",
              a.drl_accepted, a.pcl_converged, a.pcl_accepted);
  std::printf("  mean ICP iterations: drl %.1f, PCL %.1f\n", a.drl_iterations / n,
              a.pcl_iterations / n);
}

// ---- benchmark plumbing -----------------------------------------------------------------------

/// What one step did: points it processed; for registrations the ICP iterations; for whole
/// updates whether the pose was accepted (-1: not applicable).
struct Work {
  std::size_t points = 0;
  int iterations = 0;
  int accepted = -1;
};

/// One benchmark: `step(k)` handles scan k.
struct Bench {
  std::string name;
  std::function<Work(std::size_t)> step;
};

double passSeconds(const Bench& b, std::size_t n) {
  const auto t0 = Clock::now();
  for (std::size_t k = 0; k < n; ++k) benchmark::DoNotOptimize(b.step(k).points);
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Same rule as Google Benchmark's --benchmark_filter (regex search, leading '-' negates), so
/// that the calibration pass only runs for benchmarks that will run.
bool selected(const std::string& name) {
  std::string filter = benchmark::GetBenchmarkFilter();
  if (filter.empty() || filter == "all") return true;
  const bool negate = filter.front() == '-';
  if (negate) filter.erase(0, 1);
  return std::regex_search(name, std::regex(filter)) != negate;
}

void registerBench(Bench b, double seconds_per_repetition) {
  if (!selected(b.name)) return;
  const std::size_t n = g->cases.size();
  const double pass = passSeconds(b, n);  // also warms caches and buffers
  const auto passes =
      static_cast<std::size_t>(std::clamp(std::ceil(seconds_per_repetition / pass), 1.0, 1000.0));
  auto step = b.step;
  auto body = [step, n](benchmark::State& state) {
    std::size_t k = 0;
    double points = 0, iterations = 0, accepted = 0;
    bool has_accepted = false;
    for (auto _ : state) {
      const Work w = step(k);
      points += static_cast<double>(w.points);
      iterations += w.iterations;
      if (w.accepted >= 0) {
        has_accepted = true;
        accepted += w.accepted;
      }
      if (++k == n) k = 0;
    }
    using C = benchmark::Counter;
    state.counters["points"] = C(points, C::kAvgIterations);
    if (iterations > 0) state.counters["icp_iterations"] = C(iterations, C::kAvgIterations);
    if (has_accepted) state.counters["accepted"] = C(accepted, C::kAvgIterations);
    state.SetItemsProcessed(state.iterations());
  };
  benchmark::RegisterBenchmark(b.name.c_str(), body)
      ->Iterations(static_cast<benchmark::IterationCount>(passes * n))
      ->Repetitions(5)
      ->ReportAggregatesOnly(true)
      ->UseRealTime()
      ->Unit(benchmark::kMicrosecond);
}

}  // namespace

int main(int argc, char** argv) {
  return drl::bench::benchmarkMain("bench_planar", argc, argv, [&] {
    double seconds = 0.5;
    if (const char* env = std::getenv("DRL_BENCH_SECONDS"); env && *env) seconds = std::atof(env);

    auto scene = drl::bench::loadJarvis();
    if (!scene) return;
    auto fixture = std::make_unique<Fixture>();
    Fixture& f = *fixture;
    g = fixture.get();
    f.scene = std::move(*scene);
    f.odom_id = f.scene.tf.frameId(drl::bench::JarvisScene::kOdomFrame);
    f.base_id = f.scene.tf.frameId(drl::bench::JarvisScene::kBaseFrame);
    f.grid_map = drl::makePlanarMap<drl::LookupGrid2>(f.scene.grid, f.cfg);
    f.kd_map = drl::makePlanarMap<drl::KdTree2>(f.scene.grid, f.cfg);
    prepareCases(f);
    const std::size_t n = f.cases.size();
    if (n == 0) throw drl::Error("no usable navigation scan");

    // ---- drl, stage by stage ----
    auto assembler = std::make_shared<drl::ScanAssembler>(assemblyConfig(f.cfg));
    auto cloud = std::make_shared<drl::PointCloud>();
    auto preprocessor = std::make_shared<drl::PlanarPreprocessor<>>(drl::makePlanarPreprocessor(
        f.cfg.preprocessing.min_range, f.cfg.preprocessing.max_range,
        f.cfg.preprocessing.voxel_size, f.cfg.preprocessing.max_points, f.cfg.preprocessing.seed));
    auto filtered = std::make_shared<std::vector<Eigen::Vector2f>>();
    const drl::Icp2<drl::PointToLine> p2l(f.cfg.tracking.icp);
    const drl::Icp2<drl::PointToPoint> p2p(f.cfg.tracking.icp);
    const drl::EuclideanValidator validator;
    const drl::ValidationConfig vcfg = f.cfg.localizer.tracking_validation;
    drl::ValidationConfig vcfg_without_free_space = vcfg;
    vcfg_without_free_space.max_free_space_violation_ratio = 1.0;
    vcfg_without_free_space.max_free_space_crossing_ratio = 1.0;

    std::vector<Bench> benches;
    benches.push_back({"BM_Assembly", [&f, assembler, cloud](std::size_t k) {
                         const ScanCase& c = f.cases[k];
                         return Work{assembler->assemble(*c.scan, f.scene.tf, *cloud)};
                       }});
    benches.push_back({"BM_Preprocess", [&f, preprocessor, filtered](std::size_t k) {
                         const ScanCase& c = f.cases[k];
                         preprocessor->apply(c.cloud, *filtered);
                         benchmark::DoNotOptimize(filtered->data());
                         return Work{c.cloud.size()};
                       }});
    auto registration = [&](const char* name, const auto& icp, const auto& map) {
      benches.push_back({name, [&f, &icp, &map](std::size_t k) {
                           const ScanCase& c = f.cases[k];
                           drl::RegistrationResult r = icp.align(map, c.points, c.guess);
                           benchmark::DoNotOptimize(r);
                           return Work{c.points.size(), r.iterations};
                         }});
    };
    registration("BM_Registration_PointToLine_LookupGrid", p2l, f.grid_map);
    registration("BM_Registration_PointToLine_KdTree", p2l, f.kd_map);
    registration("BM_Registration_PointToPoint_LookupGrid", p2p, f.grid_map);
    registration("BM_Registration_PointToPoint_KdTree", p2p, f.kd_map);
    auto validation = [&](const char* name, const drl::ValidationConfig& vc) {
      benches.push_back({name, [&f, &validator, &vc](std::size_t k) {
                           const ScanCase& c = f.cases[k];
                           drl::Validation v = validator.validate(vc, c.tracking, f.grid_map,
                                                                  c.points, c.guess, std::nullopt);
                           benchmark::DoNotOptimize(v);
                           return Work{c.points.size(), 0, v.accepted ? 1 : 0};
                         }});
    };
    // As configured (the free-space check walks 64 beams), and DRL's metrics alone.
    validation("BM_Validation", vcfg);
    validation("BM_Validation_WithoutFreeSpace", vcfg_without_free_space);

    // ---- drl, whole update: raw scan -> assembly -> odometry -> update (validated pose) ----
    // setPose(guess_k) first (a few assignments, inside the timing): it clears the last
    // odometry, so the update starts exactly from guess_k, as in the replay.
    auto localizer =
        std::make_shared<Localizer>(drl::makePlanarLocalizer<Localizer>(f.scene.grid, f.cfg));
    auto whole_assembler = std::make_shared<drl::ScanAssembler>(assemblyConfig(f.cfg));
    auto whole_cloud = std::make_shared<drl::PointCloud>();
    benches.push_back(
        {"BM_WholeUpdate_drl", [&f, localizer, whole_assembler, whole_cloud](std::size_t k) {
           const ScanCase& c = f.cases[k];
           localizer->setPose(c.guess, c.stamp);
           whole_assembler->assemble(*c.scan, f.scene.tf, *whole_cloud);
           const drl::Pose3 odom = f.scene.tf.lookup(f.odom_id, f.base_id, c.stamp);
           drl::UpdateReport r = localizer->update(*whole_cloud, odom, c.stamp);
           benchmark::DoNotOptimize(r);
           return Work{whole_cloud->size(), r.registration.iterations, r.accepted() ? 1 : 0};
         }});

    // ---- PCL ----
    auto pcl_fast = std::make_shared<PclPipeline>(f.grid_map.points, f.cfg, true);
    auto pcl_default = std::make_shared<PclPipeline>(f.grid_map.points, f.cfg, false);
    {
      // What PCL's default ICP set-up pays again on every align()
      // (BM_WholeUpdate_PCL_TreeRebuiltPerAlign).
      std::vector<double> ms;
      for (int i = 0; i < 21; ++i) {
        const auto t0 = Clock::now();
        pcl_default->tree->setInputCloud(pcl_default->target);
        ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      }
      std::sort(ms.begin(), ms.end());
      std::printf("PCL kd-tree (FLANN) build over the %zu map points: median %.3f ms\n",
                  pcl_default->target->size(), ms[ms.size() / 2]);
    }

    // Pose agreement, computed once (not timed).
    auto agreement = [&](PclPipeline& p, bool own_preprocessing) {
      Agreement a;
      for (const ScanCase& c : f.cases) {
        const auto r =
            own_preprocessing ? p.onCloud(c.cloud, c.guess) : p.onPoints(c.points, c.guess);
        const drl::Pose2 drl_pose = drl::toPose2(c.drl_pose);
        a.dt.push_back(
            (r.pose.topRightCorner<2, 1>().cast<double>() - drl_pose.translation()).norm());
        a.dyaw.push_back(yawDiff(std::atan2(r.pose(1, 0), r.pose(0, 0)), drl::yawOf(drl_pose)));
        a.pcl_converged += r.converged;
        a.pcl_accepted += r.accepted;
        a.pcl_iterations += r.iterations;
        a.drl_iterations += c.tracking.iterations;
        a.drl_accepted += c.status == drl::Status::Tracking || c.status == drl::Status::Recovered;
      }
      return a;
    };
    printAgreement("PCL ICP on drl's 500 points", agreement(*pcl_fast, false));
    printAgreement("PCL ICP with VoxelGrid + RandomSample", agreement(*pcl_fast, true));
    std::printf("(drl pose = the warm-up replay's pose; both started from the same guesses)\n");

    benches.push_back({"BM_Registration_PCL", [&f, pcl_fast](std::size_t k) {
                         const ScanCase& c = f.cases[k];
                         PclCloud& src = *pcl_fast->source;
                         src.resize(c.points.size());
                         for (std::size_t i = 0; i < c.points.size(); ++i) {
                           src[i] = PclPoint(c.points[i].x(), c.points[i].y(), 0.0f);
                         }
                         pcl_fast->icp.setInputSource(pcl_fast->source);
                         pcl_fast->icp.align(pcl_fast->aligned, PclPipeline::toMatrix(c.guess));
                         benchmark::DoNotOptimize(pcl_fast->aligned.data());
                         return Work{c.points.size(), pcl_fast->icp.iterations()};
                       }});
    auto pcl_whole = [&](const char* name, std::shared_ptr<PclPipeline> p, bool own) {
      benches.push_back(
          {name, [&f, p, own](std::size_t k) {
             const ScanCase& c = f.cases[k];
             const auto r = own ? p->onCloud(c.cloud, c.guess) : p->onPoints(c.points, c.guess);
             benchmark::DoNotOptimize(r);
             return Work{own ? c.cloud.size() : c.points.size(), r.iterations, r.accepted ? 1 : 0};
           }});
    };
    pcl_whole("BM_WholeUpdate_PCL", pcl_fast, false);
    pcl_whole("BM_WholeUpdate_PCL_OwnPreprocessing", pcl_fast, true);
    pcl_whole("BM_WholeUpdate_PCL_TreeRebuiltPerAlign", pcl_default, false);

    std::fflush(stdout);
    for (auto& b : benches) registerBench(std::move(b), seconds);
    drl::bench::runRegistered();
  });
}
