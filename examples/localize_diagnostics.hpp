#pragma once
// drl_localize's per-update diagnostics (--diagnostics OUT.csv), for the 3 DoF and the 6 DoF
// replays: one header line, then one row per update. The columns both share are written by
// the same code, so the two files stay comparable column by column.

#include <cmath>
#include <cstdio>

#include "drl/core/pose.hpp"
#include "drl/pipeline/update_report.hpp"

namespace drl::examples {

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
constexpr const char* kRegistration =
    "points_in,points_filtered,iterations,termination,correspondences,rmse,inlier_ratio,"
    "inlier_rmse,";

}  // namespace diagnostics_detail

inline void writePlanarDiagnosticsHeader(std::FILE* f) {
  using namespace diagnostics_detail;
  std::fprintf(f, "%sx,y,yaw,%s%s\n", kHead, kRegistration,
               "inlier_angular_coverage,outlier_angular_dominance,correction_translation,"
               "correction_rotation_deg,assembly_ms,filtering_ms,normals_ms,registration_ms,"
               "validation_ms,total_ms,update_with_assembly_ms,global_ms,global_hypotheses,"
               "global_validated,ambiguous,best_over_rival");
}

/// `assembly_ms`: scan assembly (de-skew); `full_ms`: scan to validated pose.
inline void writePlanarDiagnosticsRow(std::FILE* f, double stamp, const UpdateReport& r,
                                      double assembly_ms, double full_ms) {
  using namespace diagnostics_detail;
  const auto& v = r.validation;
  const auto& t = r.timings;
  writeHead(f, stamp, r);
  std::fprintf(f, "%.6f,%.6f,%.6f,", r.pose.translation().x(), r.pose.translation().y(),
               yawOf(r.pose));
  writeRegistration(f, r);
  std::fprintf(f, "%.4f,%.4f,%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%u,%u,%d,%.4f\n",
               v.inlier_angular_coverage, v.outlier_angular_dominance, v.correction_translation,
               degrees(v.correction_rotation), assembly_ms, t.filtering * 1e3, t.normals * 1e3,
               t.registration * 1e3, t.validation * 1e3, t.total * 1e3, full_ms, t.global * 1e3,
               r.global.distinct, r.global.validated, r.ambiguous() ? 1 : 0,
               std::isfinite(r.global.best_over_rival) ? r.global.best_over_rival : -1.0);
}

inline void writeSpatialDiagnosticsHeader(std::FILE* f) {
  using namespace diagnostics_detail;
  std::fprintf(f, "%sx,y,z,roll,pitch,yaw,%s%s\n", kHead, kRegistration,
               "correction_translation,correction_rotation_deg,load_ms,filtering_ms,"
               "registration_ms,validation_ms,global_ms,total_ms,cloud_to_pose_ms");
}

/// `load_ms`: cloud file read; `full_ms`: cloud to validated pose.
inline void writeSpatialDiagnosticsRow(std::FILE* f, double stamp, const UpdateReport& r,
                                       double load_ms, double full_ms) {
  using namespace diagnostics_detail;
  const auto& v = r.validation;
  const auto& t = r.timings;
  const Eigen::Vector3d p = r.pose.translation();
  const Eigen::Vector3d ypr = r.pose.linear().eulerAngles(2, 1, 0);  // yaw, pitch, roll
  writeHead(f, stamp, r);
  std::fprintf(f, "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,", p.x(), p.y(), p.z(), ypr[2], ypr[1], ypr[0]);
  writeRegistration(f, r);
  std::fprintf(f, "%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n", v.correction_translation,
               degrees(v.correction_rotation), load_ms, t.filtering * 1e3, t.registration * 1e3,
               t.validation * 1e3, t.global * 1e3, t.total * 1e3, full_ms);
}

}  // namespace drl::examples
