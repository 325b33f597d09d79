#pragma once
// drl_localize's per-update diagnostics (--diagnostics OUT.csv), for the 3 DoF and the 6 DoF
// replays: one header line, then one row per update. The columns both share are written by
// the same code, so the two files stay comparable column by column.

#include <cmath>
#include <cstdio>

#include "drl/core/pose.hpp"
#include "drl/pipeline/update_report.hpp"

namespace drl::examples {

/// Which replay writes: the 3 DoF one (x, y, yaw; angular coverage, normals and global-stage
/// columns) or the 6 DoF one (x, y, z, roll, pitch, yaw).
enum class Diagnostics { Planar, Spatial };

namespace diagnostics_detail {

/// stamp,status,stage,input_flags,reject_reasons,
inline void writeHead(std::FILE* f, double stamp, const UpdateReport& r) {
  std::fprintf(f, "%.9f,%s,%s,%u,%s,", stamp, toString(r.status), toString(r.stage), r.input_flags,
               rejectReasonsToString(r.validation.reasons).c_str());
}

/// points_in,points_filtered,iterations,termination,correspondences,rmse,inlier_ratio,
/// inlier_rmse,
inline void writeRegistration(std::FILE* f, const UpdateReport& r) {
  const auto& g = r.registration;
  std::fprintf(f, "%u,%u,%d,%s,%u,%.6f,%.4f,%.6f,", r.points_in, r.points_filtered, g.iterations,
               toString(g.termination), g.correspondences, g.rmse, r.validation.inlier_ratio,
               r.validation.inlier_rmse);
}

constexpr const char* kHead = "stamp,status,stage,input_flags,reject_reasons,";
constexpr const char* kMapUpdate = "map_update_ms,map_updated";
/// The pose covariance's upper triangle (drl/pipeline/covariance.hpp: the base's pose in the
/// map frame, x y z in metres, roll pitch yaw as rotations about the map's axes in radians):
/// x, y and yaw for the 3 DoF replay, all six for the 6 DoF one.
constexpr const char* kAxisNames[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
constexpr int kPlanarAxes[3] = {0, 1, 5};

template <class Visit>
void forEachCovarianceEntry(Diagnostics kind, Visit&& visit) {
  const int n = kind == Diagnostics::Planar ? 3 : 6;
  for (int a = 0; a < n; ++a)
    for (int b = a; b < n; ++b) {
      const int i = kind == Diagnostics::Planar ? kPlanarAxes[a] : a;
      const int j = kind == Diagnostics::Planar ? kPlanarAxes[b] : b;
      visit(i, j);
    }
}
constexpr const char* kRegistration =
    "points_in,points_filtered,iterations,termination,correspondences,rmse,inlier_ratio,"
    "inlier_rmse,";

}  // namespace diagnostics_detail

inline void writeDiagnosticsHeader(std::FILE* f, Diagnostics kind) {
  using namespace diagnostics_detail;
  const bool planar = kind == Diagnostics::Planar;
  std::fprintf(
      f, "%s%s%s%s", kHead, planar ? "x,y,yaw," : "x,y,z,roll,pitch,yaw,", kRegistration,
      planar ? "inlier_angular_coverage,outlier_angular_dominance,free_space_violation_ratio,"
               "free_space_crossing_ratio,correction_translation,"
               "correction_rotation_deg,assembly_ms,filtering_ms,normals_ms,"
               "registration_ms,validation_ms,total_ms,update_with_assembly_ms,global_ms,"
               "global_hypotheses,global_validated,ambiguous,best_over_rival,best_over_mirrored,"
             : "free_space_violation_ratio,free_space_crossing_ratio,"
               "correction_translation,correction_rotation_deg,load_ms,filtering_ms,"
               "registration_ms,validation_ms,global_ms,total_ms,cloud_to_pose_ms,");
  forEachCovarianceEntry(
      kind, [&](int i, int j) { std::fprintf(f, "cov_%s_%s,", kAxisNames[i], kAxisNames[j]); });
  std::fprintf(f, "%s\n", kMapUpdate);
}

/// One update. `input_ms`: scan assembly (3 DoF) or cloud file read (6 DoF); `full_ms`: from
/// the raw input to the validated pose.
inline void writeDiagnosticsRow(std::FILE* f, Diagnostics kind, double stamp, const UpdateReport& r,
                                double input_ms, double full_ms) {
  using namespace diagnostics_detail;
  const auto& v = r.validation;
  const auto& t = r.timings;
  const Eigen::Vector3d p = r.pose.translation();
  writeHead(f, stamp, r);
  if (kind == Diagnostics::Planar) {
    std::fprintf(f, "%.6f,%.6f,%.6f,", p.x(), p.y(), yawOf(r.pose));
  } else {
    const Eigen::Vector3d ypr = r.pose.linear().eulerAngles(2, 1, 0);  // yaw, pitch, roll
    std::fprintf(f, "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,", p.x(), p.y(), p.z(), ypr[2], ypr[1], ypr[0]);
  }
  writeRegistration(f, r);
  if (kind == Diagnostics::Planar) {
    std::fprintf(
        f,
        "%.4f,%.4f,%.4f,%.4f,%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%u,%u,%d,%.4f,%.4f,",
        v.inlier_angular_coverage, v.outlier_angular_dominance, v.free_space_violation_ratio,
        v.free_space_crossing_ratio, v.correction_translation, degrees(v.correction_rotation),
        input_ms, t.filtering * 1e3, t.normals * 1e3, t.registration * 1e3, t.validation * 1e3,
        t.total * 1e3, full_ms, t.global * 1e3, r.global.distinct, r.global.validated,
        r.ambiguous() ? 1 : 0,
        std::isfinite(r.global.best_over_rival) ? r.global.best_over_rival : -1.0,
        std::isfinite(r.global.best_over_mirrored) ? r.global.best_over_mirrored : -1.0);
  } else {
    std::fprintf(f, "%.4f,%.4f,%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,",
                 v.free_space_violation_ratio, v.free_space_crossing_ratio,
                 v.correction_translation, degrees(v.correction_rotation), input_ms,
                 t.filtering * 1e3, t.registration * 1e3, t.validation * 1e3, t.global * 1e3,
                 t.total * 1e3, full_ms);
  }
  forEachCovarianceEntry(kind, [&](int i, int j) { std::fprintf(f, "%.6g,", r.covariance(i, j)); });
  // map_update_ms,map_updated (the MapUpdater's time; 1 when it changed the map)
  std::fprintf(f, "%.4f,%d\n", t.map_update * 1e3, r.map_updated ? 1 : 0);
}

}  // namespace drl::examples
