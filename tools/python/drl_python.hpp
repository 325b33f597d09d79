#pragma once
// Shared pieces of drl's Python module (pybind11): argument conversion with errors that name
// the argument, and the binders each translation unit of the module defines. The module is
// split into several files so that its localizer instantiations compile in parallel.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <drl/compiled/row_major_points.hpp>
#include <drl/core/pose.hpp>
#include <drl/pipeline/planar_pipeline_config.hpp>
#include <drl/pipeline/spatial_pipeline_config.hpp>
#include <string>

namespace drl::python {

namespace py = pybind11;

/// (N, 3) points, one per row, as NumPy lays out a C-contiguous array: viewed, not copied.
template <class Scalar>
using PointRows = Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::RowMajor>;
template <class Scalar>
using PointRowsView = compiled::RowMajorPoints<Scalar>;  // the type the compiled localizers take

/// Points given from Python: a view of the caller's C-contiguous (N, 3) float32 / float64
/// array, or a copy (to double, exact for float32) of anything else accepted: (N, 2) arrays
/// (z = 0), other strides, other float types, sequences. `copied` says which.
struct PointsArg {
  const float* f = nullptr;   // float32 view
  const double* d = nullptr;  // float64 view or the copy
  Eigen::Index rows = 0;
  bool copied = false;
  py::object keep_alive;  // the array the view points into

  /// Calls fn with the points as a drl cloud (drl/core/cloud_traits.hpp: Eigen maps).
  template <class Fn>
  decltype(auto) visit(Fn&& fn) const {
    if (f) return fn(PointRowsView<float>(f, rows, 3));
    return fn(PointRowsView<double>(d, rows, 3));
  }
};

/// Checks `obj` (named `name` in errors): a 2-D array-like of shape (N, 2) or (N, 3) (only
/// (N, 3) when `allow_2d` is false) of float32 / float64. Copies go to `scratch`, reused from
/// call to call. TypeError for a wrong type or dtype, ValueError for a wrong shape and, when
/// `require_finite`, for a non-finite coordinate (naming the row).
PointsArg pointsArg(const py::handle& obj, const char* name, bool allow_2d,
                    PointRows<double>& scratch, bool require_finite);

/// A pose: a 4 x 4 homogeneous matrix, or with `planar` also (x, y, yaw). ValueError naming
/// `name` when it is not finite or its rotation is not a rotation.
Pose3 poseArg(const py::handle& obj, const char* name, bool planar);

/// Raises FileNotFoundError when `path` does not exist (before any reader sees it).
std::string existingFile(const py::handle& path, const char* name);

/// A YAML document from a Python dict (nested dicts, lists, bool, int, float, str, None),
/// for the parameter loaders; TypeError naming the key path for anything else.
YAML::Node yamlFromPython(const py::handle& obj, const std::string& path);

/// Parameters from `obj`: None (the defaults), a parameter file path (str or os.PathLike) or
/// a dict of the same sections and keys; every error names the file or dict key (drl.Error).
PlanarPipelineConfig planarConfigArg(const py::handle& obj);
SpatialPipelineConfig spatialConfigArg(const py::handle& obj);

/// What both of those do, with `load` one of drl's loaders (loadPlanarConfig,
/// loadSpatialConfig), which take a file path or a parsed document and its name.
template <class Config, class Load>
Config configArg(const py::handle& obj, Load&& load) {
  Config c;
  if (obj.is_none()) return c;
  if (py::isinstance<py::dict>(obj)) {
    load(yamlFromPython(obj, ""), std::string("parameter dict"), c);
  } else {
    load(existingFile(obj, "config"), c);
  }
  return c;
}

// Binders, one per translation unit.
void bindCommon(py::module_& m);   // errors, maps, reports (module.cpp)
void bindPlanar(py::module_& m);   // PlanarLocalizer (planar.cpp)
void bindSpatial(py::module_& m);  // SpatialLocalizer, load_point_cloud (spatial.cpp)
void bindAlign(py::module_& m);    // align (align.cpp)
void bindReplay(py::module_& m);   // Dataset, ScanReplay (replay.cpp)

}  // namespace drl::python
