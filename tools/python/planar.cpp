// drl.PlanarLocalizer: the 3 DoF pipeline drl_localize runs (drl/pipeline/
// configured_planar_localizer.hpp), from a map_server grid and a parameter file or dict.

#include <drl/adapters/yaml_config.hpp>
#include <drl/adapters/yaml_occupancy_grid.hpp>
#include <drl/compiled/configured_planar_localizers.hpp>
#include <memory>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "drl_python.hpp"

namespace drl::python {

PlanarPipelineConfig planarConfigArg(const py::handle& obj) {
  return configArg<PlanarPipelineConfig>(
      obj, [](auto&&... args) { loadPlanarConfig(std::forward<decltype(args)>(args)...); });
}

namespace {

/// The localizer behind the Python class and the buffer its copied input goes to.
struct PlanarLocalizerBinding {
  PlanarLocalizerBinding(const OccupancyGrid& grid, const PlanarPipelineConfig& c)
      : localizer(grid, c) {}
  template <class Fn>
  decltype(auto) visit(Fn&& fn) {
    return localizer.visit(std::forward<Fn>(fn));
  }

  RuntimePlanarLocalizer localizer;
  PointRows<double> scratch;  // copied input, reused from update to update
  bool last_input_copied = false;
};

OccupancyGrid gridArg(const py::handle& map) {
  if (py::isinstance<OccupancyGrid>(map)) return map.cast<OccupancyGrid>();
  return loadOccupancyGrid(existingFile(map, "map"));
}

}  // namespace

void bindPlanar(py::module_& m) {
  py::class_<PlanarLocalizerBinding>(
      m, "PlanarLocalizer",
      "3 DoF localization against a map_server grid: tracking, recovery, global localization "
      "(global.method), validation and map update, as drl_localize runs them.")
      .def(py::init([](const py::handle& map, const py::handle& config) {
             const PlanarPipelineConfig c = planarConfigArg(config);
             const OccupancyGrid grid = gridArg(map);
             py::gil_scoped_release release;  // map preparation takes a while on big grids
             return std::make_unique<PlanarLocalizerBinding>(grid, c);
           }),
           py::arg("map"), py::arg("config") = py::none(),
           "map: a drl.OccupancyGrid or a map_server yaml path; config: None, a parameter file "
           "path or a dict of its sections (unknown keys are errors).")
      .def(
          "set_pose",
          [](PlanarLocalizerBinding& b, const py::handle& pose, double stamp) {
            const Pose3 p = poseArg(pose, "pose", true);
            b.visit([&](auto& l) { l.setPose(p, stamp); });
          },
          py::arg("pose"), py::arg("stamp") = 0.0,
          "The robot's pose in the map (4 x 4 or (x, y, yaw)), as RViz's initial pose sets it.")
      .def(
          "clear_pose", [](PlanarLocalizerBinding& b) { b.visit([](auto& l) { l.clearPose(); }); },
          "Forget the pose: the next update starts the global stage.")
      .def_property_readonly("pose",
                             [](PlanarLocalizerBinding& b) -> py::object {
                               const std::optional<Pose3> p =
                                   b.visit([](auto& l) { return l.pose(); });
                               if (!p) return py::none();
                               return py::cast(Eigen::Matrix4d(p->matrix()));
                             })
      .def_property_readonly(
          "lost",
          [](PlanarLocalizerBinding& b) { return b.visit([](auto& l) { return l.lost(); }); })
      .def_readonly("last_input_copied", &PlanarLocalizerBinding::last_input_copied,
                    "whether the last update's points were copied (False: a C-contiguous (N, 3) "
                    "float32 / float64 array was read in place)")
      .def(
          "update",
          [](PlanarLocalizerBinding& b, const py::handle& points, const py::handle& odometry,
             double stamp, const py::handle& no_return_ends) {
            const PointsArg p = pointsArg(points, "points", true, b.scratch, false);
            const Pose3 odom =
                odometry.is_none() ? Pose3::Identity() : poseArg(odometry, "odometry", true);
            std::vector<Eigen::Vector3f> ends;
            if (!no_return_ends.is_none()) {
              PointRows<double> s;
              const PointsArg e = pointsArg(no_return_ends, "no_return_ends", true, s, true);
              e.visit([&](const auto& rows) {
                ends.reserve(static_cast<std::size_t>(rows.rows()));
                for (Eigen::Index i = 0; i < rows.rows(); ++i)
                  ends.emplace_back(rows.row(i).transpose().template cast<float>());
              });
            }
            b.last_input_copied = p.copied;
            py::gil_scoped_release release;
            return b.visit([&](auto& l) {
              l.map_updater.setNoReturnBeams(std::span<const Eigen::Vector3f>(ends));
              return p.visit([&](const auto& cloud) { return l.update(cloud, odom, stamp); });
            });
          },
          py::arg("points"), py::arg("odometry") = py::none(), py::arg("stamp") = 0.0,
          py::arg("no_return_ends") = py::none(),
          "One update. points: (N, 2) or (N, 3) in the robot base frame (non-finite points are "
          "dropped by the preprocessing, as from a laser); odometry: the base in the odometry "
          "frame (4 x 4 or (x, y, yaw); None: no odometry); stamp: seconds; no_return_ends: "
          "far ends of beams that returned nothing (occupancy map update). The GIL is "
          "released while it runs.")
      .def(
          "map_points",
          [](PlanarLocalizerBinding& b) {
            return b.visit([](auto& l) {
              const auto& pts = l.map().points;
              py::array_t<float> a({static_cast<py::ssize_t>(pts.size()), py::ssize_t{2}});
              float* out = a.mutable_data();
              for (const auto& q : pts) {
                *out++ = q.x();
                *out++ = q.y();
              }
              return a;
            });
          },
          "The map's points (M, 2), including what the map update added.");
}

}  // namespace drl::python
