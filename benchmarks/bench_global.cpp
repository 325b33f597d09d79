// Global localization benchmarks on the real Jarvis recording (paper section 2.3): every 5th
// navigation scan alone, no prior, the protocol of tests/test_global_2d.cpp. Each timed
// iteration localizes one scan from nothing, cycling through the scans:
//
//   BM_Global_BranchAndBound_Search   drl's branch-and-bound search alone (hypotheses)
//   BM_Global_BranchAndBound_Search_OneRotationPerRoot
//                                     the same without rotation groups (rotation_group_levels
//                                     0: Cartographer's roots, one per rotation)
//   BM_Global_BranchAndBound_Update   the Localizer's whole update without a pose: search,
//                                     refinement of every hypothesis, validation, ranking
//   BM_Global_Features_Update         the same with drl's feature stage (FPFH through PCL,
//                                     drl's seeded RANSAC with pre-rejection)
//   BM_Global_PCL_Prerejective        plain PCL on the same scans: the same FPFH surface and
//                                     descriptors (every surface point, as PCL's tutorial),
//                                     pcl::SampleConsensusPrerejective, no refinement
//
// Every benchmark reports `success` (share of scans whose accepted pose is within 10 cm / 3 deg
// of the ground truth) and `wrong` (share accepted but farther), so speed is never read
// without the result it bought. The map's precomputation (grids, map features, PCL's
// descriptor kd-tree) is done before timing. Single thread, wall time, median of 3 runs.

// clang-format off
#include "pcl_registration_warnings.hpp"  // first: PCL's registration templates are used here
// clang-format on
#include <benchmark/benchmark.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/registration/transformation_estimation_2D.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <drl/adapters/pcl_feature_global.hpp>
#include <drl/eval/trajectory_evaluation.hpp>
#include <drl/global/branch_and_bound_2d.hpp>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/pipeline/planar_pipeline_config.hpp>
#include <drl/replay/scan_replay.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bench_support.hpp"

namespace {

using Features = drl::FeatureGlobalEstimator<drl::descriptors::Fpfh>;
using BnbLocalizer =
    drl::PlanarLocalizer<drl::PointToLine, drl::PointToLine, drl::BranchAndBound2D>;
using FeatureLocalizer = drl::PlanarLocalizer<drl::PointToLine, drl::PointToLine, Features>;

struct ScanCase {
  drl::PointCloud cloud;                // assembled (de-skewed) scan, base frame
  std::vector<Eigen::Vector2f> points;  // preprocessed as the pipeline does
  drl::Pose3 truth;                     // ground truth in the map frame
};

struct Outcome {
  bool accepted = false;
  drl::Pose3 pose = drl::Pose3::Identity();
};

bool near(const drl::Pose3& a, const drl::Pose3& b) {
  const drl::Pose3 d = a.inverse(Eigen::Isometry) * b;
  return d.translation().norm() <= 0.10 && drl::rotationAngle(d.linear()) <= drl::radians(3.0);
}

void registerGlobal(const std::string& name, const std::vector<ScanCase>& cases,
                    std::function<Outcome(const ScanCase&)> run) {
  benchmark::RegisterBenchmark(name.c_str(),
                               [&cases, run](benchmark::State& state) {
                                 std::size_t k = 0;
                                 double success = 0, wrong = 0;
                                 for (auto _ : state) {
                                   const ScanCase& c = cases[k];
                                   const Outcome o = run(c);
                                   if (o.accepted) (near(o.pose, c.truth) ? success : wrong) += 1;
                                   if (++k == cases.size()) k = 0;
                                 }
                                 using C = benchmark::Counter;
                                 state.counters["success"] = C(success, C::kAvgIterations);
                                 state.counters["wrong"] = C(wrong, C::kAvgIterations);
                               })
      ->Iterations(static_cast<benchmark::IterationCount>(cases.size()))
      ->Repetitions(3)
      ->ReportAggregatesOnly(true)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
}

/// A FeatureSet as the PCL clouds SampleConsensusPrerejective takes.
struct PclFeatures {
  pcl::PointCloud<pcl::PointNormal>::Ptr points{new pcl::PointCloud<pcl::PointNormal>};
  pcl::PointCloud<pcl::FPFHSignature33>::Ptr descriptors{new pcl::PointCloud<pcl::FPFHSignature33>};
};

PclFeatures toPcl(const drl::FeatureSet& f) {
  PclFeatures out;
  for (std::size_t i = 0; i < f.size(); ++i) {
    pcl::PointNormal p;
    p.x = f.points[i].x();
    p.y = f.points[i].y();
    p.z = f.points[i].z();
    p.normal_x = f.normals[i].x();
    p.normal_y = f.normals[i].y();
    p.normal_z = f.normals[i].z();
    out.points->push_back(p);
    pcl::FPFHSignature33 d;
    std::copy_n(f.descriptor_data(i), 33, d.histogram);
    out.descriptors->push_back(d);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  return drl::bench::benchmarkMain("bench_global", argc, argv, [&] {
    auto scene = drl::bench::loadJarvis();
    if (!scene) return;
    drl::PlanarPipelineConfig cfg;
    cfg.tracking.icp.max_time = 1e9;  // the same work on every run, whatever the load
    cfg.recovery.icp.max_time = 1e9;
    drl::ScanAssemblyConfig ac = cfg.assembly;
    ac.target_frame = drl::bench::JarvisScene::kBaseFrame;
    ac.fixed_frame = drl::bench::JarvisScene::kOdomFrame;
    drl::ScanReplay replay(scene->data, {drl::bench::JarvisScene::kNavTopic}, ac);
    auto pre = drl::makePlanarPreprocessor(cfg.preprocessing.min_range, cfg.preprocessing.max_range,
                                           cfg.preprocessing.voxel_size,
                                           cfg.preprocessing.max_points, cfg.preprocessing.seed);
    // Ground truth in the map frame: datasets README (static correction, 0.135 s latency).
    const drl::Trajectory gt = drl::eval::sortedByStamp(scene->data.ground_truth);
    const drl::Pose3 correction_inv =
        drl::toPose3(drl::makePose2(-14.51151285146342, -3.732753388857713, 0.02680906954013))
            .inverse();
    std::vector<ScanCase> cases;
    for (std::size_t k = 0; k < replay.size(); k += 5) {
      const std::optional<drl::ReplayInput> in = replay.inputIfCovered(k);
      if (!in) continue;
      const auto g = drl::eval::interpolateAt(gt, in->stamp - 0.135, 0.5);
      if (!g) continue;
      ScanCase c;
      c.cloud = *in->cloud;
      c.truth = correction_inv * *g;
      pre.apply(c.cloud, c.points);
      cases.push_back(std::move(c));
    }
    std::printf("Jarvis: %zu scans (every 5th navigation scan with ground truth)\n", cases.size());
    if (cases.empty()) throw drl::Error("no usable scan");

    // ---- drl ----
    auto bnb_loc =
        std::make_shared<BnbLocalizer>(drl::makePlanarLocalizer<BnbLocalizer>(scene->grid, cfg));
    auto search = std::make_shared<drl::BranchAndBound2D>(cfg.global.branch_and_bound);
    search->prepare(bnb_loc->map());
    registerGlobal("BM_Global_BranchAndBound_Search", cases, [search, bnb_loc](const ScanCase& c) {
      const auto h = search->estimate(bnb_loc->map(), c.points);
      benchmark::DoNotOptimize(h.data());
      // The search's best hypothesis, unrefined and unvalidated: its "success" is how often
      // the best lattice pose is already within 10 cm / 3 deg.
      return h.empty() ? Outcome{} : Outcome{true, h.front().pose};
    });
    drl::BranchAndBoundConfig one_per_root;  // the defaults (cfg leaves them) without groups
    one_per_root.rotation_group_levels = 0;
    auto search_without_groups = std::make_shared<drl::BranchAndBound2D>(one_per_root);
    search_without_groups->prepare(bnb_loc->map());
    registerGlobal("BM_Global_BranchAndBound_Search_OneRotationPerRoot", cases,
                   [search_without_groups, bnb_loc](const ScanCase& c) {
                     const auto h = search_without_groups->estimate(bnb_loc->map(), c.points);
                     benchmark::DoNotOptimize(h.data());
                     return h.empty() ? Outcome{} : Outcome{true, h.front().pose};
                   });
    // clearPose() before every update: each scan is localized from nothing. The stamps must
    // keep increasing across passes (an older stamp is ignored as time going backwards).
    auto clock = std::make_shared<double>(0.0);
    registerGlobal("BM_Global_BranchAndBound_Update", cases, [bnb_loc, clock](const ScanCase& c) {
      bnb_loc->clearPose();
      const drl::UpdateReport r = bnb_loc->update(c.cloud, drl::Pose3::Identity(), *clock += 1.0);
      return Outcome{r.accepted(), r.pose};
    });
    auto feature_loc = std::make_shared<FeatureLocalizer>(
        drl::makePlanarLocalizer<FeatureLocalizer>(scene->grid, cfg));
    registerGlobal("BM_Global_Features_Update", cases, [feature_loc, clock](const ScanCase& c) {
      feature_loc->clearPose();
      const drl::UpdateReport r =
          feature_loc->update(c.cloud, drl::Pose3::Identity(), *clock += 1.0);
      return Outcome{r.accepted(), r.pose};
    });

    // ---- plain PCL: the same descriptors on every surface point, PCL's RANSAC ----
    drl::FeatureConfig fc = drl::FeatureGlobalConfig{}.features;
    fc.keypoints.method = drl::KeypointMethod::All;
    std::vector<Eigen::Vector3f> map3;
    for (const auto& p : bnb_loc->map().points) map3.emplace_back(p.x(), p.y(), 0.0f);
    auto map_features = std::make_shared<PclFeatures>(
        toPcl(drl::computeFeatures<drl::descriptors::Fpfh>(map3, drl::FeatureSpace::Planar, fc)));
    auto ransac =
        std::make_shared<pcl::SampleConsensusPrerejective<pcl::PointNormal, pcl::PointNormal,
                                                          pcl::FPFHSignature33>>();
    ransac->setInputTarget(map_features->points);
    ransac->setTargetFeatures(map_features->descriptors);  // builds the descriptor kd-tree once
    ransac->setMaximumIterations(50000);
    ransac->setNumberOfSamples(3);
    ransac->setCorrespondenceRandomness(3);
    ransac->setSimilarityThreshold(0.9f);
    ransac->setMaxCorrespondenceDistance(0.1);
    ransac->setInlierFraction(0.3f);  // drl's feature stage uses the same fraction
    // Samples estimated in SE(2), as for drl: PCL's default SVD estimation in SE(3) also
    // accepts mirror images of the room (a 180 degree roll maps the scan plane onto itself).
    ransac->setTransformationEstimation(
        pcl::registration::TransformationEstimation2D<pcl::PointNormal, pcl::PointNormal>::Ptr(
            new pcl::registration::TransformationEstimation2D<pcl::PointNormal, pcl::PointNormal>));
    std::printf("PCL baseline: %zu map surface points with FPFH (radius %.2f m)\n",
                map_features->points->size(), static_cast<double>(fc.descriptor.radius));
    registerGlobal("BM_Global_PCL_Prerejective", cases, [ransac, fc](const ScanCase& c) {
      std::vector<Eigen::Vector3f> src;
      for (const auto& p : c.points) src.emplace_back(p.x(), p.y(), 0.0f);
      const PclFeatures s =
          toPcl(drl::computeFeatures<drl::descriptors::Fpfh>(src, drl::FeatureSpace::Planar, fc));
      ransac->setInputSource(s.points);
      ransac->setSourceFeatures(s.descriptors);
      pcl::PointCloud<pcl::PointNormal> aligned;
      ransac->align(aligned);
      if (!ransac->hasConverged()) return Outcome{};
      // A 2D user keeps x, y and yaw of PCL's SE(3) result.
      const drl::Pose3 t(ransac->getFinalTransformation().cast<double>());
      return Outcome{true, drl::toPose3(drl::toPose2(t))};
    });

    drl::bench::runRegistered();
  });
}
