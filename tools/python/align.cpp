// drl.align: registration on its own, in the style of small_gicp's and Open3D's Python
// functions: a target cloud, a source cloud, an initial guess, a method.

#include <drl/pipeline/spatial_localizer.hpp>
#include <drl/registration/gicp.hpp>
#include <drl/registration/icp_3d.hpp>
#include <drl/registration/ndt.hpp>
#include <drl/search/kdtree.hpp>
#include <string>
#include <vector>

#include "drl_python.hpp"

namespace drl::python {

namespace {

std::vector<Eigen::Vector3f> floatPoints(const PointsArg& p) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(static_cast<std::size_t>(p.rows));
  p.visit([&](const auto& rows) {
    for (Eigen::Index i = 0; i < rows.rows(); ++i)
      out.emplace_back(rows.row(i).transpose().template cast<float>());
  });
  return out;
}

/// The settings every method shares, written into its config (NDT matches cells, not points
/// within a distance: it keeps its own correspondence rule).
struct AlignSettings {
  float max_distance = 1.0f;
  int max_iterations = 50;
  double max_time = 10.0;
  double min_information_ratio = 1e-2;

  template <class Config>
  Config applyTo(Config c) const {
    if constexpr (requires { c.max_correspondence_distance; })
      c.max_correspondence_distance = max_distance;
    c.max_iterations = max_iterations;
    c.max_time = max_time;
    c.min_information_ratio = min_information_ratio;
    return c;
  }
};

RegistrationResult align(const PointsArg& target, const PointsArg& source, const Pose3& init,
                         const std::string& method, const AlignSettings& s, int normal_neighbours,
                         float ndt_resolution) {
  const float max_distance = s.max_distance;
  SpatialPipelineConfig c;  // only the map preparation's part is used
  c.tracking.icp.max_correspondence_distance = max_distance;
  c.recovery.icp.max_correspondence_distance = max_distance;
  c.map.voxel_size = 0.0f;
  c.map.normal_neighbours = static_cast<std::uint32_t>(normal_neighbours);
  const SpatialMap<KdTree3> map =
      target.visit([&](const auto& cloud) { return makeSpatialMap<KdTree3>(cloud, c); });
  const std::vector<Eigen::Vector3f> src = floatPoints(source);
  if (method == "point_to_plane")
    return Icp3<PointToPlane>(s.applyTo(Icp3Config{})).align(map, src, init);
  if (method == "point_to_point")
    return Icp3<PointToPoint>(s.applyTo(Icp3Config{})).align(map, src, init);
  if (method == "gicp") {
    Gicp gicp(s.applyTo(GicpConfig{}));
    gicp.prepare(map);
    return gicp.align(map, src, init);
  }
  NdtConfig nc;
  nc.resolution = ndt_resolution;
  Ndt3 ndt(s.applyTo(nc));
  ndt.prepare(map);
  return ndt.align(map, src, init);
}

}  // namespace

void bindAlign(py::module_& m) {
  py::class_<RegistrationResult>(m, "AlignResult", "The result of drl.align.")
      .def_property_readonly(
          "transform", [](const RegistrationResult& r) { return Eigen::Matrix4d(r.pose.matrix()); },
          "source frame in the target frame (4 x 4)")
      .def_property_readonly("converged",
                             [](const RegistrationResult& r) {
                               return r.termination == Termination::Converged ||
                                      r.termination == Termination::ErrorPlateau;
                             })
      .def_property_readonly("termination",
                             [](const RegistrationResult& r) { return toString(r.termination); })
      .def_readonly("iterations", &RegistrationResult::iterations)
      .def_readonly("correspondences", &RegistrationResult::correspondences)
      .def_readonly("rmse", &RegistrationResult::rmse)
      .def_readonly("information", &RegistrationResult::information,
                    "6 x 6 over (x, y, z, roll, pitch, yaw) of the last iteration (J^T W J)")
      .def("__repr__", [](const RegistrationResult& r) {
        return std::string("<drl.AlignResult ") + toString(r.termination) + ", " +
               std::to_string(r.iterations) + " iterations, rmse " + std::to_string(r.rmse) + ">";
      });
  m.def(
      "align",
      [](const py::handle& target, const py::handle& source, const py::handle& init,
         const std::string& method, float max_correspondence_distance, int max_iterations,
         double max_time, int normal_neighbours, float ndt_resolution,
         double min_information_ratio) {
        if (method != "point_to_plane" && method != "point_to_point" && method != "gicp" &&
            method != "ndt") {
          throw py::value_error(
              "method must be 'point_to_plane', 'point_to_point', 'gicp' or "
              "'ndt', got '" +
              method + "'");
        }
        if (!(max_correspondence_distance > 0.0f) || !std::isfinite(max_correspondence_distance))
          throw py::value_error("max_correspondence_distance must be positive");
        if (max_iterations < 1) throw py::value_error("max_iterations must be at least 1");
        if (!(max_time > 0.0)) throw py::value_error("max_time must be positive");
        if (normal_neighbours < 3) throw py::value_error("normal_neighbours must be at least 3");
        if (!(ndt_resolution > 0.0f)) throw py::value_error("ndt_resolution must be positive");
        if (!(min_information_ratio >= 0.0 && min_information_ratio < 1.0))
          throw py::value_error("min_information_ratio must be within [0, 1)");
        PointRows<double> target_scratch, source_scratch;
        const PointsArg t = pointsArg(target, "target", false, target_scratch, true);
        const PointsArg s = pointsArg(source, "source", false, source_scratch, true);
        if (t.rows == 0) throw py::value_error("target is empty");
        if (s.rows == 0) throw py::value_error("source is empty");
        const Pose3 guess = init.is_none() ? Pose3::Identity() : poseArg(init, "init", false);
        py::gil_scoped_release release;
        const AlignSettings settings{max_correspondence_distance, max_iterations, max_time,
                                     min_information_ratio};
        return align(t, s, guess, method, settings, normal_neighbours, ndt_resolution);
      },
      py::arg("target"), py::arg("source"), py::arg("init") = py::none(),
      py::arg("method") = "point_to_plane", py::arg("max_correspondence_distance") = 1.0f,
      py::arg("max_iterations") = 50, py::arg("max_time") = 10.0, py::arg("normal_neighbours") = 10,
      py::arg("ndt_resolution") = 0.5f, py::arg("min_information_ratio") = 1e-2,
      "Aligns source (N, 3) to target (M, 3) from init (source in target, 4 x 4): "
      "point_to_plane (target normals by PCA over normal_neighbours), point_to_point, gicp "
      "or ndt. Target and source must be finite. termination 'degenerate': a pose came out but "
      "its weakest direction (normalised information) has less than min_information_ratio of "
      "the strongest's.");
}

}  // namespace drl::python
