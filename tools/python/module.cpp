// drl's Python module: maps, the 3 DoF and 6 DoF localizers, registration on its own, and
// dataset replay, with NumPy arrays in and out (docs/python.md). This file holds the module
// definition, the argument conversions and the types every part shares (errors, maps,
// reports); the localizers are compiled in their own files (planar.cpp, spatial.cpp).

#include <cerrno>
#include <cmath>
#include <drl/adapters/yaml_occupancy_grid.hpp>
#include <drl/core/error.hpp>
#include <drl/core/occupancy_grid.hpp>
#include <drl/core/transform_buffer.hpp>
#include <drl/pipeline/update_report.hpp>
#include <drl/registration/registration_result.hpp>
#include <drl/validation/validation.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "drl_python.hpp"

namespace drl::python {

namespace {

std::string typeName(const py::handle& obj) {
  return py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>();
}

}  // namespace

PointsArg pointsArg(const py::handle& obj, const char* name, bool allow_2d,
                    PointRows<double>& scratch, bool require_finite) {
  const std::string shapes = allow_2d ? "(N, 2) or (N, 3)" : "(N, 3)";
  py::array array;
  if (py::isinstance<py::array>(obj)) {
    array = py::reinterpret_borrow<py::array>(obj);
  } else if (py::isinstance<py::sequence>(obj) && !py::isinstance<py::str>(obj)) {
    array = py::module_::import("numpy").attr("asarray")(obj, "float64");
  } else {
    throw py::type_error(std::string(name) + " must be a NumPy array of shape " + shapes +
                         ", got " + typeName(obj));
  }
  const py::dtype dtype = array.dtype();
  const char kind = dtype.kind();
  if (kind != 'f') {
    throw py::type_error(std::string(name) + " must hold float32 or float64 values, got dtype " +
                         py::str(static_cast<py::handle>(dtype)).cast<std::string>());
  }
  if (array.ndim() != 2 || !(array.shape(1) == 3 || (allow_2d && array.shape(1) == 2))) {
    std::string got = "(";
    for (py::ssize_t k = 0; k < array.ndim(); ++k)
      got += (k ? ", " : "") + std::to_string(array.shape(k));
    got += array.ndim() == 1 ? ",)" : ")";
    throw py::value_error(std::string(name) + " must have shape " + shapes + ", got " + got);
  }
  PointsArg out;
  out.rows = static_cast<Eigen::Index>(array.shape(0));
  const bool c_contiguous = (array.flags() & py::array::c_style) != 0;
  if (array.shape(1) == 3 && c_contiguous && dtype.is(py::dtype::of<float>())) {
    out.f = static_cast<const float*>(array.data());
  } else if (array.shape(1) == 3 && c_contiguous && dtype.is(py::dtype::of<double>())) {
    out.d = static_cast<const double*>(array.data());
  } else {
    // Any other layout or float type: one copy into the reused scratch rows, exact for
    // float16 / float32 (long double rounds to double).
    const auto as_double =
        py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
    if (!as_double) throw py::error_already_set();
    const auto v = as_double.unchecked<2>();
    scratch.resize(out.rows, 3);
    for (Eigen::Index i = 0; i < out.rows; ++i) {
      scratch(i, 0) = v(i, 0);
      scratch(i, 1) = v(i, 1);
      scratch(i, 2) = array.shape(1) == 3 ? v(i, 2) : 0.0;
    }
    out.d = scratch.data();
    out.copied = true;
  }
  if (require_finite) {
    for (Eigen::Index i = 0; i < out.rows; ++i) {
      const bool finite = out.f ? PointRowsView<float>(out.f, out.rows, 3).row(i).allFinite()
                                : PointRowsView<double>(out.d, out.rows, 3).row(i).allFinite();
      if (!finite) {
        throw py::value_error(std::string(name) + " holds a non-finite coordinate in row " +
                              std::to_string(i));
      }
    }
  }
  out.keep_alive = array;
  return out;
}

Pose3 poseArg(const py::handle& obj, const char* name, bool planar) {
  const std::string expected = planar ? "a 4 x 4 matrix or (x, y, yaw)" : "a 4 x 4 matrix";
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a)
    throw py::type_error(std::string(name) + " must be " + expected + ", got " + typeName(obj));
  Pose3 pose = Pose3::Identity();
  if (planar && a.ndim() == 1 && a.shape(0) == 3) {
    const auto v = a.unchecked<1>();
    pose = toPose3(makePose2(v(0), v(1), v(2)));
  } else if (a.ndim() == 2 && a.shape(0) == 4 && a.shape(1) == 4) {
    const auto v = a.unchecked<2>();
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = v(r, c);
    if (!m.allFinite()) throw py::value_error(std::string(name) + " is not finite");
    const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
    const bool rigid = (rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
                       rot.determinant() > 0.0 &&
                       m.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-12);
    if (!rigid) {
      throw py::value_error(std::string(name) +
                            " is not a rigid transform (its rotation block must be orthonormal "
                            "with determinant 1 and its last row 0 0 0 1)");
    }
    pose.matrix() = m;
  } else {
    throw py::value_error(std::string(name) + " must be " + expected);
  }
  if (!isFinite(pose)) throw py::value_error(std::string(name) + " is not finite");
  return pose;
}

std::string existingFile(const py::handle& path, const char* name) {
  if (!py::isinstance<py::str>(path) &&
      !py::isinstance(path, py::module_::import("os").attr("PathLike"))) {
    throw py::type_error(std::string(name) + " must be a path (str or os.PathLike), got " +
                         typeName(path));
  }
  const std::string file = py::str(py::module_::import("os").attr("fspath")(path));
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    PyErr_SetObject(PyExc_FileNotFoundError,
                    py::make_tuple(ENOENT, std::string(name) + ": no such file", file).ptr());
    throw py::error_already_set();
  }
  return file;
}

YAML::Node yamlFromPython(const py::handle& obj, const std::string& path) {
  const std::string where = path.empty() ? "the parameter dict" : "parameter '" + path + "'";
  if (obj.is_none()) return YAML::Node(YAML::NodeType::Null);
  if (py::isinstance<py::bool_>(obj)) return YAML::Node(obj.cast<bool>() ? "true" : "false");
  if (py::isinstance<py::int_>(obj)) return YAML::Node(py::str(obj).cast<std::string>());
  if (py::isinstance<py::float_>(obj)) {
    // repr: the shortest text that reads back to the same double.
    return YAML::Node(py::repr(obj).cast<std::string>());
  }
  if (py::isinstance<py::str>(obj)) return YAML::Node(obj.cast<std::string>());
  if (py::isinstance<py::dict>(obj)) {
    YAML::Node map(YAML::NodeType::Map);
    for (const auto& [key, value] : py::reinterpret_borrow<py::dict>(obj)) {
      if (!py::isinstance<py::str>(key))
        throw py::type_error(where + ": keys must be str, got " + typeName(key));
      const std::string k = key.cast<std::string>();
      map[k] = yamlFromPython(value, path.empty() ? k : path + "." + k);
    }
    return map;
  }
  if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj)) {
    YAML::Node seq(YAML::NodeType::Sequence);
    std::size_t k = 0;
    for (const auto& item : py::reinterpret_borrow<py::sequence>(obj))
      seq.push_back(yamlFromPython(item, path + "[" + std::to_string(k++) + "]"));
    return seq;
  }
  throw py::type_error(where + " must be a dict, list, bool, int, float, str or None, got " +
                       typeName(obj));
}

namespace {

py::dict validationDict(const Validation& v) {
  py::dict d;
  d["accepted"] = v.accepted;
  d["reasons"] = rejectReasonsToString(v.reasons);
  d["points"] = v.points;
  d["inliers"] = v.inliers;
  d["inlier_ratio"] = v.inlier_ratio;
  d["inlier_rmse"] = v.inlier_rmse;
  d["inlier_angular_coverage"] = v.inlier_angular_coverage;
  d["outlier_angular_dominance"] = v.outlier_angular_dominance;
  d["correction_translation"] = v.correction_translation;
  d["correction_rotation"] = v.correction_rotation;
  d["from_last_translation"] = v.from_last_translation;
  d["from_last_rotation"] = v.from_last_rotation;
  d["free_space_beams"] = v.free_space_beams;
  d["free_space_crossing_ratio"] = v.free_space_crossing_ratio;
  d["free_space_violation_ratio"] = v.free_space_violation_ratio;
  return d;
}

void bindOccupancyGrid(py::module_& m) {
  py::class_<OccupancyGrid>(m, "OccupancyGrid",
                            "A map_server occupancy grid: cells -1 unknown, 0..100 occupancy, row "
                            "0 at the bottom (the map's y axis points up the rows).")
      .def(py::init(
               [](const py::array_t<std::int8_t, py::array::c_style | py::array::forcecast>& cells,
                  double resolution, const py::handle& origin) {
                 if (cells.ndim() != 2)
                   throw py::value_error("cells must be a 2-D array (height, width)");
                 if (!(resolution > 0.0) || !std::isfinite(resolution))
                   throw py::value_error("resolution must be positive and finite");
                 OccupancyGrid g;
                 g.resolution = resolution;
                 g.height = static_cast<int>(cells.shape(0));
                 g.width = static_cast<int>(cells.shape(1));
                 const Pose3 o = poseArg(origin, "origin", true);
                 g.origin = toPose2(o);
                 g.cells.assign(cells.data(), cells.data() + cells.size());
                 for (const std::int8_t c : g.cells) {
                   if (c < -1 || c > 100)
                     throw py::value_error("cells must hold -1 (unknown) or 0..100, got " +
                                           std::to_string(int{c}));
                 }
                 return g;
               }),
           py::arg("cells"), py::arg("resolution"),
           py::arg("origin") = py::make_tuple(0.0, 0.0, 0.0))
      .def_readonly("width", &OccupancyGrid::width)
      .def_readonly("height", &OccupancyGrid::height)
      .def_readonly("resolution", &OccupancyGrid::resolution)
      .def_property_readonly("origin",
                             [](const OccupancyGrid& g) {
                               const Eigen::Rotation2Dd r(g.origin.rotation());
                               return py::make_tuple(g.origin.translation().x(),
                                                     g.origin.translation().y(), r.angle());
                             })
      .def_property_readonly("cells",
                             [](const OccupancyGrid& g) {
                               py::array_t<std::int8_t> a({g.height, g.width});
                               std::copy(g.cells.begin(), g.cells.end(), a.mutable_data());
                               return a;
                             })
      .def("__repr__", [](const OccupancyGrid& g) {
        return "<drl.OccupancyGrid " + std::to_string(g.width) + " x " + std::to_string(g.height) +
               " cells of " + std::to_string(g.resolution) + " m>";
      });
  m.def(
      "load_occupancy_grid",
      [](const py::handle& path) { return loadOccupancyGrid(existingFile(path, "path")); },
      py::arg("path"), "Reads a map_server map (yaml + image); drl.Error names the file and key.");
}

void bindReports(py::module_& m) {
  py::class_<UpdateReport>(m, "UpdateReport", "What one localization update did.")
      .def_readonly("stamp", &UpdateReport::stamp)
      .def_property_readonly(
          "pose", [](const UpdateReport& r) { return r.pose.matrix(); },
          "robot base in the map (4 x 4): the accepted pose, or the prediction")
      .def_property_readonly("guess", [](const UpdateReport& r) { return r.guess.matrix(); })
      .def_property_readonly("status", [](const UpdateReport& r) { return toString(r.status); })
      .def_property_readonly("stage", [](const UpdateReport& r) { return toString(r.stage); })
      .def_property_readonly("accepted", &UpdateReport::accepted)
      .def_property_readonly("ambiguous", &UpdateReport::ambiguous)
      .def_readonly("input_flags", &UpdateReport::input_flags)
      .def_readonly("points_in", &UpdateReport::points_in)
      .def_readonly("points_filtered", &UpdateReport::points_filtered)
      .def_readonly("point_budget", &UpdateReport::point_budget,
                    "sample size the time budget chose (0: no preprocessing.max_update_time)")
      .def_readonly("covariance", &UpdateReport::covariance,
                    "6 x 6 over (x, y, z, roll, pitch, yaw) of the accepted pose")
      .def_readonly("consecutive_failures", &UpdateReport::consecutive_failures)
      .def_readonly("map_updated", &UpdateReport::map_updated)
      .def_property_readonly("registration",
                             [](const UpdateReport& r) {
                               py::dict d;
                               d["termination"] = toString(r.registration.termination);
                               d["iterations"] = r.registration.iterations;
                               d["correspondences"] = r.registration.correspondences;
                               d["rmse"] = r.registration.rmse;
                               d["information"] = r.registration.information;
                               return d;
                             })
      .def_property_readonly("validation",
                             [](const UpdateReport& r) { return validationDict(r.validation); })
      .def_property_readonly(
          "tracking_validation",
          [](const UpdateReport& r) { return validationDict(r.tracking_validation); })
      .def_property_readonly("timings",
                             [](const UpdateReport& r) {
                               py::dict d;  // seconds
                               d["filtering"] = r.timings.filtering;
                               d["normals"] = r.timings.normals;
                               d["registration"] = r.timings.registration;
                               d["validation"] = r.timings.validation;
                               d["global"] = r.timings.global;
                               d["map_update"] = r.timings.map_update;
                               d["total"] = r.timings.total;
                               return d;
                             })
      .def_property_readonly("global_ran", [](const UpdateReport& r) { return r.global.ran; })
      .def_property_readonly(
          "global_hypotheses",
          [](const UpdateReport& r) {
            py::list hypotheses;
            for (std::uint32_t k = 0; k < r.global.reported; ++k) {
              const ReportedHypothesis& h = r.global.hypotheses[k];
              py::dict d;
              d["pose"] = h.pose.matrix();
              d["search_score"] = h.search_score;
              d["score"] = h.score;
              d["over_rival"] = h.over_rival;
              d["validated"] = h.validated;
              hypotheses.append(d);
            }
            return hypotheses;
          },
          "the global stage's best distinct refined hypotheses, best first")
      .def("__repr__", [](const UpdateReport& r) {
        return std::string("<drl.UpdateReport ") + toString(r.status) + " stage " +
               toString(r.stage) + ">";
      });
}

}  // namespace

void bindCommon(py::module_& m) {
  // drl::Error: a bad file, key or value, with a message naming it. TransformError (a
  // transform the dataset does not cover at that time) is a drl.Error too.
  // Translators run newest first, so TransformError's is tried before Error's.
  auto& error = py::register_exception<Error>(m, "Error", PyExc_ValueError);
  py::register_exception<TransformError>(m, "TransformError", error.ptr());
  bindOccupancyGrid(m);
  bindReports(m);
}

}  // namespace drl::python

PYBIND11_MODULE(drl, m) {
  m.doc() =
      "drl: Dynamic Robot Localization. 3 DoF and 6 DoF localization against a map (tracking, "
      "recovery, global localization, validation, map update), registration, dataset replay.";
  drl::python::bindCommon(m);
  drl::python::bindPlanar(m);
  drl::python::bindSpatial(m);
  drl::python::bindAlign(m);
  drl::python::bindReplay(m);
}
