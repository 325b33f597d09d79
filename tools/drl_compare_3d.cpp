// drl_compare_3d: drl's 6 DoF tracking against PCL's registration on the same simulated depth
// frames. Renders the simulated Kinect sequences of tests/test_spatial_tracking.cpp (ASL arena,
// free-fly / translation / rotation paths, 300 frames at 30 Hz, same seeds) once, in memory,
// and feeds every frame to several localizers that differ only in their registration policy:
//   drl           Icp3<PointToPlane> (the ready-made SpatialLocalizer)
//   pcl_icp_p2pl  pcl::IterativeClosestPointWithNormals (drl::PclIcpPointToPlane)
//   pcl_gicp      pcl::GeneralizedIterativeClosestPoint (drl::PclGicp)
//   pcl_ndt       pcl::NormalDistributionsTransform (drl::PclNdt)
// Same preprocessing (SpatialPreprocessor), same validation thresholds, same recovery /
// re-acquisition logic (the policy with the recovery reach; OrientationSearch while lost), same
// initial pose. Prints, per path and method, the accepted updates, the error of the accepted
// poses against the ground truth (mean +- std, max) and the median registration and update
// times. This is a measurement for the documentation, not a test.
//
//   drl_compare_3d [--map FILE.ply] [--motion free-fly|translation|rotation|all]
//                  [--methods drl,pcl_icp_p2pl,pcl_gicp,pcl_ndt] [--frames N]
//
// PCL's kd-tree (FLANN) opens an OpenMP region per query; preload ../shared/tools'
// gomp_inline_shim.so to see PCL without that overhead (results are identical).

// clang-format off
#include "pcl_registration_warnings.hpp"  // first: PCL's registration templates are used here
#include "drl/adapters/pcl_gicp.hpp"  // next: see its note on GCC warnings
#include "drl/adapters/pcl_icp_point_to_plane.hpp"
#include "drl/adapters/pcl_ndt.hpp"
// clang-format on

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "drl/adapters/pcl_io.hpp"
#include "drl/eval/statistics.hpp"
#include "drl/eval/trajectory_evaluation.hpp"
#include "drl/pipeline/spatial_localizer.hpp"
#include "drl/sim/camera_trajectory.hpp"
#include "drl/sim/depth_camera.hpp"
#include "drl/sim/random.hpp"
#include "drl/sim/surfel_map.hpp"
#include "pcl_baseline_config.hpp"
#include "program_options.hpp"
#include "program_report.hpp"

namespace {

using Map = drl::SpatialMap<drl::VoxelHash3>;

/// One method: a localizer behind a type-erased update.
struct Method {
  std::string name;
  std::function<void(const drl::Pose3&, double)> set_pose;
  std::function<drl::UpdateReport(const drl::PointCloud&, double)> update;
  // results of the current path
  std::vector<double> trans, rot, reg_ms, total_ms;
  int accepted = 0, lost = 0;
  double max_t = 0, max_r = 0;
};

template <class L>
Method makeMethod(const std::string& name, std::shared_ptr<L> loc) {
  Method m;
  m.name = name;
  loc->preprocess.setSensorPose(drl::sim::opticalFromLink());
  m.set_pose = [loc](const drl::Pose3& p, double t) { loc->setPose(p, t); };
  m.update = [loc](const drl::PointCloud& c, double t) {
    return loc->update(c, drl::Pose3::Identity(), t);
  };
  return m;
}

template <class Policy>
using PclLocalizer =
    drl::Localizer<drl::Override<drl::SpatialPolicies<>, drl::WithMap<Map>,
                                 drl::WithTracking<Policy>, drl::WithRecovery<Policy>>>;

template <class Policy>
std::shared_ptr<PclLocalizer<Policy>> makePcl(const Map& map, const drl::SpatialPipelineConfig& cfg,
                                              Policy tracking, Policy recovery) {
  using L = PclLocalizer<Policy>;
  auto loc = std::make_shared<L>(map, drl::SpatialPreprocessor(cfg.preprocessing),
                                 std::move(tracking), std::move(recovery), cfg.localizer);
  loc->global.config = cfg.reacquisition;
  return loc;
}

constexpr const char* kProgram = "drl_compare_3d";

struct Options {
  std::string map = "../shared/datasets/asl_arena/flying_arena_map.ply";  // from the project root
  std::string motions = "all";
  std::string methods = "drl,pcl_icp_p2pl,pcl_gicp,pcl_ndt";
  int frames = 300;
};

void addOptions(CLI::App& app, Options& o) {
  app.add_option("--map", o.map, "point map with normals (.ply / .pcd)")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  app.add_option("--motion", o.motions, "free-fly, translation, rotation or all")
      ->capture_default_str();
  app.add_option("--methods", o.methods, "comma-separated: drl, pcl_icp_p2pl, pcl_gicp, pcl_ndt")
      ->capture_default_str();
  app.add_option("--frames", o.frames, "frames per path (at 30 Hz)")
      ->capture_default_str()
      ->check(drl::cli::positive());
}

}  // namespace

static int run(int argc, char** argv) {
  Options o;
  CLI::App app{
      "drl's 6 DoF tracking against PCL's registration on the same simulated depth "
      "frames; prints accuracy and times per path and method.",
      kProgram};
  addOptions(app, o);
  if (const auto code = drl::cli::parse(app, argc, argv)) return *code;
  const std::string& map_path = o.map;
  const std::string& motions = o.motions;
  const std::string& methods = o.methods;
  const int frames = o.frames;
  try {
    const drl::PointCloud cloud = drl::loadPointCloudFile(map_path);
    const drl::sim::SurfelMap surfels = drl::sim::SurfelMap::fromCloud(cloud);
    const drl::SpatialPipelineConfig cfg;
    const Map map = drl::makeSpatialMap<drl::VoxelHash3>(cloud, cfg);
    std::vector<drl::sim::CameraMotion> paths;
    if (motions == "all") {
      paths = {drl::sim::CameraMotion::FreeFly, drl::sim::CameraMotion::Translation,
               drl::sim::CameraMotion::Rotation};
    } else {
      paths = {drl::sim::parseCameraMotion(motions)};
    }
    std::printf("map %s: %zu points; %d frames per path, 640 x 480 Kinect model\n",
                map_path.c_str(), map.points.size(), frames);
    std::printf("%-12s %-13s %9s %22s %9s %22s %9s %9s %9s\n", "path", "method", "accepted",
                "translation mm", "max mm", "rotation deg", "max deg", "reg ms", "update ms");
    for (const auto motion : paths) {
      std::vector<Method> ms;
      auto want = [&](const char* n) {
        return ("," + methods + ",").find(std::string(",") + n + ",") != std::string::npos;
      };
      if (want("drl"))
        ms.push_back(
            makeMethod("drl", std::make_shared<drl::SpatialLocalizer<>>(
                                  drl::makeSpatialLocalizer<drl::SpatialLocalizer<>>(map, cfg))));
      if (want("pcl_icp_p2pl")) {
        ms.push_back(makeMethod(
            "pcl_icp_p2pl",
            makePcl(map, cfg,
                    drl::PclIcpPointToPlane(
                        drl::examples::pclConfigFrom<drl::PclIcpConfig>(cfg.tracking.icp)),
                    drl::PclIcpPointToPlane(
                        drl::examples::pclConfigFrom<drl::PclIcpConfig>(cfg.recovery.icp)))));
      }
      if (want("pcl_gicp")) {
        ms.push_back(makeMethod(
            "pcl_gicp",
            makePcl(
                map, cfg,
                drl::PclGicp(drl::examples::pclConfigFrom<drl::PclGicpConfig>(cfg.tracking.icp)),
                drl::PclGicp(drl::examples::pclConfigFrom<drl::PclGicpConfig>(cfg.recovery.icp)))));
      }
      if (want("pcl_ndt")) {
        auto ndt = [&](const drl::Icp3Config& icp) {
          auto c = drl::examples::pclConfigFrom<drl::PclNdtConfig>(icp);
          c.resolution = 0.2f;
          return drl::PclNdt(c);
        };
        ms.push_back(
            makeMethod("pcl_ndt", makePcl(map, cfg, ndt(cfg.tracking.icp), ndt(cfg.recovery.icp))));
      }
      if (ms.empty()) throw drl::cli::BadInput("no known method in --methods '" + methods + "'");

      drl::sim::CameraTrajectoryOptions o;
      o.motion = motion;
      const drl::sim::CameraTrajectory path(o, surfels.min.cast<double>(),
                                            surfels.max.cast<double>());
      drl::sim::DepthCamera camera(drl::sim::DepthCameraModel::kinect());
      const double t0 = 100.0;
      // As in the test: the initial pose 2 cm and 1 deg off the truth.
      for (auto& m : ms)
        m.set_pose(path.pose(0.0) * drl::makePose3(0.02, -0.01, 0.01, 0.0, 0.01, 0.01), t0);
      drl::PointCloud frame;
      for (int k = 0; k < frames; ++k) {
        const double t = k / 30.0;
        const drl::Pose3 gt = path.pose(t);
        auto rng = drl::sim::makeRng(1, static_cast<std::uint64_t>(k) + 1);
        camera.capture(surfels, gt * drl::sim::opticalFromLink(), rng, frame);
        for (auto& m : ms) {
          const drl::UpdateReport r = m.update(frame, t0 + t);
          m.reg_ms.push_back(r.timings.registration * 1e3);
          m.total_ms.push_back(r.timings.total * 1e3);
          m.lost += r.status == drl::Status::Lost;
          if (!r.accepted()) continue;
          ++m.accepted;
          const auto e = drl::eval::poseError(t0 + t, r.pose, gt, drl::eval::ErrorMode::Full6Dof);
          m.trans.push_back(e.translation * 1e3);
          m.rot.push_back(drl::degrees(e.rotation));
          m.max_t = std::max(m.max_t, e.translation * 1e3);
          m.max_r = std::max(m.max_r, drl::degrees(e.rotation));
        }
      }
      for (auto& m : ms) {
        const auto st = drl::eval::statistics(m.trans), sr = drl::eval::statistics(m.rot);
        char tr[64], ro[64];
        std::snprintf(tr, sizeof tr, "%.2f +- %.2f", st.mean, st.std_dev);
        std::snprintf(ro, sizeof ro, "%.3f +- %.3f", sr.mean, sr.std_dev);
        std::printf("%-12s %-13s %5d/%-3d %22s %9.2f %22s %9.3f %9.3f %9.3f\n",
                    drl::sim::cameraMotionName(motion), m.name.c_str(), m.accepted, frames, tr,
                    m.max_t, ro, m.max_r, drl::eval::statistics(m.reg_ms).median,
                    drl::eval::statistics(m.total_ms).median);
        std::fflush(stdout);
      }
    }
  } catch (const std::exception& e) {
    return drl::cli::reportBadInput(kProgram, e.what());
  }
  return 0;
}

// The summary on standard output is part of the result: a failed write (a full disk, a closed
// pipe) is an error, never exit 0 with the output lost.
int main(int argc, char** argv) {
  return drl::cli::finishStdout("drl_compare_3d", run(argc, argv));
}
