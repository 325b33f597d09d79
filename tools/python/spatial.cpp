// drl.SpatialLocalizer: the 6 DoF pipeline drl_localize_3d runs (drl/pipeline/
// configured_spatial_localizer.hpp), from a point map (array or PCD / PLY file) and a
// parameter file or dict; drl.load_point_cloud.

#include <drl/adapters/yaml_spatial_config.hpp>
#include <drl/compiled/configured_spatial_localizers.hpp>
#include <memory>
#include <optional>
#include <utility>
#ifdef DRL_PYTHON_HAVE_PCL
#include <drl/adapters/pcl_io.hpp>
#endif

#include "drl_python.hpp"

namespace drl::python {

SpatialPipelineConfig spatialConfigArg(const py::handle& obj) {
  return configArg<SpatialPipelineConfig>(
      obj, [](auto&&... args) { loadSpatialConfig(std::forward<decltype(args)>(args)...); });
}

namespace {

struct SpatialLocalizerBinding {
  std::unique_ptr<ConfiguredSpatialLocalizer> localizer;
  PointRows<double> scratch;
  bool last_input_copied = false;
};

py::array_t<float> pointsToArray(const std::vector<Eigen::Vector3f>& pts) {
  py::array_t<float> a({static_cast<py::ssize_t>(pts.size()), py::ssize_t{3}});
  float* out = a.mutable_data();
  for (const auto& q : pts) {
    *out++ = q.x();
    *out++ = q.y();
    *out++ = q.z();
  }
  return a;
}

#ifdef DRL_PYTHON_HAVE_PCL
PointCloud loadCloudFile(const py::handle& path) {
  return loadPointCloudFile(existingFile(path, "path"));
}
#endif

}  // namespace

void bindSpatial(py::module_& m) {
#ifdef DRL_PYTHON_HAVE_PCL
  m.def(
      "load_point_cloud",
      [](const py::handle& path) { return pointsToArray(loadCloudFile(path).points); },
      py::arg("path"),
      "Reads a .pcd or .ply file (checked before PCL reads it) into an (N, 3) float32 array; "
      "points with non-finite coordinates are dropped.");
#endif
  py::class_<SpatialLocalizerBinding>(
      m, "SpatialLocalizer",
      "6 DoF localization against a point map: tracking, recovery, orientation-search "
      "reacquisition, validation and map update, as drl_localize_3d runs them.")
      .def(py::init([](const py::handle& map, const py::handle& config) {
             const SpatialPipelineConfig c = spatialConfigArg(config);
             requireNoMapSmoothing(c, "drl.SpatialLocalizer");
             auto b = std::make_unique<SpatialLocalizerBinding>();
             if (py::isinstance<py::str>(map) ||
                 py::isinstance(map, py::module_::import("os").attr("PathLike"))) {
#ifdef DRL_PYTHON_HAVE_PCL
               const PointCloud cloud = loadCloudFile(map);
               py::gil_scoped_release release;
               b->localizer = std::make_unique<ConfiguredSpatialLocalizer>(
                   makeConfiguredSpatialLocalizer(cloud, c));
#else
               throw py::value_error("map files need PCL: this drl module was built without it");
#endif
             } else {
               // Map arrays must be finite (a scan may hold NaN returns, a map may not).
               PointRows<double> scratch;
               const PointsArg p = pointsArg(map, "map", false, scratch, true);
               py::gil_scoped_release release;
               b->localizer = p.visit([&](const auto& cloud) {
                 return std::make_unique<ConfiguredSpatialLocalizer>(
                     makeConfiguredSpatialLocalizer(cloud, c));
               });
             }
             return b;
           }),
           py::arg("map"), py::arg("config") = py::none(),
           "map: an (N, 3) float32 / float64 array (float64 maps far from the origin, e.g. UTM, "
           "keep millimetres: see docs) or a .pcd / .ply path; config: None, a parameter file "
           "path or a dict of its sections.")
      .def(
          "set_pose",
          [](SpatialLocalizerBinding& b, const py::handle& pose, double stamp) {
            b.localizer->setPose(poseArg(pose, "pose", false), stamp);
          },
          py::arg("pose"), py::arg("stamp") = 0.0)
      .def("clear_pose", [](SpatialLocalizerBinding& b) { b.localizer->clearPose(); })
      .def_property_readonly("pose",
                             [](SpatialLocalizerBinding& b) -> py::object {
                               const std::optional<Pose3> p = b.localizer->pose();
                               if (!p) return py::none();
                               return py::cast(Eigen::Matrix4d(p->matrix()));
                             })
      .def_property_readonly("lost", [](SpatialLocalizerBinding& b) { return b.localizer->lost(); })
      .def_readonly("last_input_copied", &SpatialLocalizerBinding::last_input_copied)
      .def(
          "update",
          [](SpatialLocalizerBinding& b, const py::handle& points, const py::handle& odometry,
             double stamp, const py::handle& sensor_pose) {
            const PointsArg p = pointsArg(points, "points", false, b.scratch, false);
            const Pose3 odom =
                odometry.is_none() ? Pose3::Identity() : poseArg(odometry, "odometry", false);
            const Pose3 sensor = sensor_pose.is_none() ? Pose3::Identity()
                                                       : poseArg(sensor_pose, "sensor_pose", false);
            b.last_input_copied = p.copied;
            py::gil_scoped_release release;
            b.localizer->preprocess.setSensorPose(sensor);
            return p.visit(
                [&](const auto& cloud) { return b.localizer->update(cloud, odom, stamp); });
          },
          py::arg("points"), py::arg("odometry") = py::none(), py::arg("stamp") = 0.0,
          py::arg("sensor_pose") = py::none(),
          "One update. points: (N, 3) in the sensor frame (NaN returns are dropped); "
          "odometry: the base in the odometry frame (None: constant-position prediction); "
          "sensor_pose: the sensor in the base frame (None: the identity). The GIL is released "
          "while it runs.")
      .def(
          "map_points",
          [](SpatialLocalizerBinding& b) {
            py::array_t<float> a = pointsToArray(b.localizer->map().points);
            return py::make_tuple(a, Eigen::Vector3d(b.localizer->mapOrigin()));
          },
          "(points (M, 3) float32 relative to origin, origin (3,)).");
}

}  // namespace drl::python
