#pragma once
// PCL-backed registration policies with drl's interface, to compare like for like with Icp3,
// Gicp and Ndt3:
//   PclIcp              pcl::IterativeClosestPoint (point-to-point, SVD)
//   PclIcpPointToPlane  pcl::IterativeClosestPointWithNormals (point-to-plane, linear least
//                       squares; needs map normals)
//   PclGicp             pcl::GeneralizedIterativeClosestPoint (Segal et al. 2009)
//   PclNdt              pcl::NormalDistributionsTransform (Magnusson 2009)
// prepare(map) sets the PCL target up once: target cloud, its kd-tree (handed over with
// force_no_recompute so PCL never rebuilds it), GICP's target covariances, NDT's voxel grid.
// align() only converts the source and runs PCL. The result is filled the drl way from the
// map's own search structure at the final pose (correspondences, rmse and information as in
// detail::evaluateFit: point-to-plane when the map has normals, point-to-point otherwise), so
// Degenerate is judged like drl's policies (only with map normals); PCL's termination reasons
// map onto drl's where PCL reports them.
//
// Kept out of every other header: pcl/registration headers add 16-34 s of compile time per
// translation unit. PCL's registration classes are header templates; only NDT's voxel grid lives
// in a library (pcl_filters, see below). The PCL objects are held by shared_ptr: copies of a policy
// share the prepared target and the PCL object, and align() (const) runs that object, so one policy
// (or its copies) must not align from two threads at once.

// GCC 12 at -O2/-O3 reports false maybe-uninitialized (Eigen's JacobiSVD in PCL's NDT step) and
// array-bounds (SSE loads of Eigen 3-vectors in Eigen::umeyama, which PCL's SVD estimator
// instantiates, and in PCL's LLS estimators) warnings once PCL's template code is compiled into
// the including translation unit: PCL's and Eigen's code, not ours to fix. A pragma only covers
// source lines after it, and GCC places some of these warnings in Eigen's own headers, so under
// -Werror include this header before any other header that includes Eigen.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif
#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/ndt.h>
#include <pcl/search/kdtree.h>
#ifndef DRL_PCL_FILTERS_LINKED
// NDT's voxel grids are compiled into libpcl_filters, which drl::pcl does not link: unless the
// program links it (and defines DRL_PCL_FILTERS_LINKED), compile PCL's template implementation
// into this translation unit instead (only templates: safe in several translation units).
#include <pcl/filters/impl/voxel_grid.hpp>
#include <pcl/filters/impl/voxel_grid_covariance.hpp>
#endif
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/registration/icp_3d.hpp"
#include "drl/registration/registration_result.hpp"
#include "drl/search/spatial_map.hpp"

namespace drl {

/// PclIcp and PclIcpPointToPlane.
struct PclIcpConfig {
  float max_correspondence_distance = 0.3f;  // m
  int max_iterations = 50;
  double translation_epsilon = 1e-5;     // m (PCL takes its square)
  double rotation_epsilon = 1e-5;        // rad (PCL takes its cosine)
  double relative_error_epsilon = 1e-6;  // PCL's Euclidean fitness epsilon (relative MSE)
  std::uint32_t min_correspondences = 20;
  double min_information_ratio = 1e-2;  // as Icp3Config
};

struct PclGicpConfig {
  float max_correspondence_distance = 0.3f;  // m
  int max_iterations = 50;
  double translation_epsilon = 1e-5;  // m, per element of the transform increment
  double rotation_epsilon = 1e-5;     // per element of the rotation-matrix increment
  int k_neighbours = 20;              // PCL's correspondence randomness (Segal's k)
  int max_inner_iterations = 20;      // BFGS iterations per association
  std::uint32_t min_correspondences = 20;
  double min_information_ratio = 1e-2;
};

struct PclNdtConfig {
  float resolution = 0.2f;  // m, voxel size (used by prepare)
  std::uint32_t min_points_per_cell = 6;
  double outlier_ratio = 0.55;
  double step_size = 0.1;  // More-Thuente line search maximum step (m)
  int max_iterations = 50;
  double translation_epsilon = 1e-5;  // m (PCL takes its square)
  double rotation_epsilon = 1e-5;     // rad (PCL takes its cosine)
  /// For the reported correspondences / rmse / information (drl's map search).
  float max_correspondence_distance = 0.3f;
  std::uint32_t min_correspondences = 20;
  double min_information_ratio = 1e-2;
};

namespace detail {

/// Silences PCL's console while it runs: failures come back as a Termination instead.
class PclConsoleQuiet {
 public:
  PclConsoleQuiet() : previous_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~PclConsoleQuiet() { pcl::console::setVerbosityLevel(previous_); }
  PclConsoleQuiet(const PclConsoleQuiet&) = delete;
  PclConsoleQuiet& operator=(const PclConsoleQuiet&) = delete;

 private:
  pcl::console::VERBOSITY_LEVEL previous_;
};

template <class Search>
pcl::PointCloud<pcl::PointXYZ>::Ptr toPclXyz(const SpatialMap<Search>& map) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(map.points.size());
  for (const auto& p : map.points) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return cloud;
}

template <class Search>
pcl::PointCloud<pcl::PointNormal>::Ptr toPclNormals(const SpatialMap<Search>& map) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  cloud->reserve(map.points.size());
  for (std::size_t i = 0; i < map.points.size(); ++i) {
    pcl::PointNormal q;
    q.x = map.points[i].x();
    q.y = map.points[i].y();
    q.z = map.points[i].z();
    q.normal_x = map.normals[i].x();
    q.normal_y = map.normals[i].y();
    q.normal_z = map.normals[i].z();
    q.curvature = 0.0f;
    cloud->push_back(q);
  }
  return cloud;
}

/// The finite source points into a reused PCL cloud (normals zero: the point-to-plane
/// objective uses the target's only).
template <class P>
void toPclSource(const std::vector<Eigen::Vector3f>& source, pcl::PointCloud<P>& out) {
  out.clear();
  for (const auto& s : source) {
    if (!s.allFinite()) continue;
    P q;
    q.x = s.x();
    q.y = s.y();
    q.z = s.z();
    if constexpr (requires { q.normal_x; }) {
      q.normal_x = q.normal_y = q.normal_z = 0.0f;
      q.curvature = 0.0f;
    }
    out.push_back(q);
  }
}

inline Pose3 fromPcl(const Eigen::Matrix4f& m) {
  Pose3 p = Pose3::Identity();
  p.matrix() = m.cast<double>();
  return orthonormalized(p);
}

/// Fills the drl result from PCL's pose and termination.
template <class Search>
RegistrationResult finishPcl(const SpatialMap<Search>& map,
                             const std::vector<Eigen::Vector3f>& source, const Pose3& guess,
                             const Eigen::Matrix4f& final_transform, Termination termination,
                             int iterations, float max_distance, std::uint32_t min_correspondences,
                             double min_information_ratio) {
  RegistrationResult result;
  result.iterations = iterations;
  result.pose = fromPcl(final_transform);
  if (!isFinite(result.pose)) {
    result.pose = guess;
    result.termination = Termination::InvalidInput;
    return result;
  }
  const FitEvaluation fit =
      evaluateFit(map, source, result.pose, max_distance, min_information_ratio);
  result.correspondences = fit.correspondences;
  result.rmse = fit.rmse;
  result.information = fit.information;
  result.termination = termination;
  if (fit.correspondences < min_correspondences) {
    result.termination = Termination::TooFewCorrespondences;
  } else if (result.usable() && fit.degenerate) {
    result.termination = Termination::Degenerate;
  }
  return result;
}

/// PCL ICP's convergence criteria state as a drl termination.
inline Termination fromIcpState(
    pcl::registration::DefaultConvergenceCriteria<float>::ConvergenceState state) {
  using S = pcl::registration::DefaultConvergenceCriteria<float>::ConvergenceState;
  switch (state) {
    case S::CONVERGENCE_CRITERIA_TRANSFORM:
      return Termination::Converged;
    case S::CONVERGENCE_CRITERIA_ABS_MSE:
    case S::CONVERGENCE_CRITERIA_REL_MSE:
      return Termination::ErrorPlateau;
    case S::CONVERGENCE_CRITERIA_ITERATIONS:
    case S::CONVERGENCE_CRITERIA_FAILURE_AFTER_MAX_ITERATIONS:
      return Termination::MaxIterations;
    case S::CONVERGENCE_CRITERIA_NO_CORRESPONDENCES:
    case S::CONVERGENCE_CRITERIA_NOT_CONVERGED:
      return Termination::TooFewCorrespondences;
  }
  return Termination::TooFewCorrespondences;
}

/// Gives access to the iteration count PCL keeps protected.
template <class Base>
struct PclExposed : Base {
  int iterations() const { return this->nr_iterations_; }
};

/// GICP with its target covariances computable up front (PCL only computes them lazily
/// inside the first align).
struct PclGicpExposed : pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> {
  int iterations() const { return nr_iterations_; }
  void precomputeTargetCovariances() {
    target_covariances_ = std::make_shared<MatricesVector>();
    computeCovariances<pcl::PointXYZ>(target_, tree_, *target_covariances_);
  }
};

/// The common shape of the ICP-family wrappers: a PCL object with its target prepared once.
template <class Reg, class Point>
struct PclState {
  Reg reg;
  typename pcl::PointCloud<Point>::Ptr target;
  typename pcl::search::KdTree<Point>::Ptr tree;
  typename pcl::PointCloud<Point>::Ptr source = std::make_shared<pcl::PointCloud<Point>>();
  pcl::PointCloud<Point> output;
  MapFingerprint fingerprint;

  void setTarget(typename pcl::PointCloud<Point>::Ptr cloud) {
    target = std::move(cloud);
    tree = std::make_shared<pcl::search::KdTree<Point>>();
    tree->setInputCloud(target);
    reg.setInputTarget(target);
    reg.setSearchMethodTarget(tree, true);  // built here, never again per align
  }
};

template <class State, class Search>
void requirePrepared(const std::shared_ptr<State>& state, const SpatialMap<Search>& map,
                     const char* name) {
  if (!state || !(state->fingerprint == MapFingerprint(map.points))) {
    throw Error(std::string(name) + ": prepare(map) was not called for this map");
  }
}

inline RegistrationResult invalidPclInput(const Pose3& guess) {
  RegistrationResult r;
  r.pose = isFinite(guess) ? guess : Pose3::Identity();
  return r;  // InvalidInput
}

}  // namespace detail

/// pcl::IterativeClosestPoint (point-to-point, SVD).
class PclIcp {
 public:
  static constexpr int kDof = 6;
  PclIcpConfig config;

  PclIcp() = default;
  explicit PclIcp(PclIcpConfig c) : config(c) {}

  template <class Search>
  void prepare(const SpatialMap<Search>& map) {
    state_.reset();
    if (map.empty()) return;
    auto state = std::make_shared<State>();
    state->setTarget(detail::toPclXyz(map));
    state->fingerprint = detail::MapFingerprint(map.points);
    state_ = std::move(state);
  }

  template <class Search>
  RegistrationResult align(const SpatialMap<Search>& map,
                           const std::vector<Eigen::Vector3f>& source, const Pose3& guess) const {
    if (source.empty() || map.empty() || !isFinite(guess)) {
      return detail::invalidPclInput(guess);
    }
    detail::requirePrepared(state_, map, "pcl icp");
    return run(*state_, map, source, guess, config);
  }

 private:
  using State =
      detail::PclState<detail::PclExposed<pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>>,
                       pcl::PointXYZ>;
  template <class S, class Search>
  static RegistrationResult run(S& state, const SpatialMap<Search>& map,
                                const std::vector<Eigen::Vector3f>& source, const Pose3& guess,
                                const PclIcpConfig& c) {
    detail::toPclSource(source, *state.source);
    if (state.source->size() < std::max<std::size_t>(c.min_correspondences, 3)) {
      RegistrationResult r;
      r.pose = guess;
      r.termination = Termination::TooFewCorrespondences;
      return r;
    }
    auto& reg = state.reg;
    reg.setMaxCorrespondenceDistance(c.max_correspondence_distance);
    reg.setMaximumIterations(c.max_iterations);
    reg.setTransformationEpsilon(c.translation_epsilon * c.translation_epsilon);
    reg.setTransformationRotationEpsilon(std::cos(c.rotation_epsilon));
    reg.setEuclideanFitnessEpsilon(c.relative_error_epsilon);
    reg.setInputSource(state.source);
    {
      detail::PclConsoleQuiet quiet;
      reg.align(state.output, guess.matrix().cast<float>());
    }
    const auto criteria = reg.getConvergeCriteria();
    const Termination t = criteria ? detail::fromIcpState(criteria->getConvergenceState())
                                   : Termination::TooFewCorrespondences;
    return detail::finishPcl(map, source, guess, reg.getFinalTransformation(), t, reg.iterations(),
                             c.max_correspondence_distance, c.min_correspondences,
                             c.min_information_ratio);
  }

  std::shared_ptr<State> state_;
  friend class PclIcpPointToPlane;
};

/// pcl::IterativeClosestPointWithNormals (point-to-plane LLS); needs map normals.
class PclIcpPointToPlane {
 public:
  static constexpr int kDof = 6;
  PclIcpConfig config;

  PclIcpPointToPlane() = default;
  explicit PclIcpPointToPlane(PclIcpConfig c) : config(c) {}

  template <class Search>
  void prepare(const SpatialMap<Search>& map) {
    state_.reset();
    if (map.empty() || !map.hasNormals()) return;
    auto state = std::make_shared<State>();
    state->setTarget(detail::toPclNormals(map));
    state->fingerprint = detail::MapFingerprint(map.points);
    state_ = std::move(state);
  }

  template <class Search>
  RegistrationResult align(const SpatialMap<Search>& map,
                           const std::vector<Eigen::Vector3f>& source, const Pose3& guess) const {
    if (source.empty() || map.empty() || !map.hasNormals() || !isFinite(guess)) {
      return detail::invalidPclInput(guess);
    }
    detail::requirePrepared(state_, map, "pcl icp point-to-plane");
    // PCL's linear least squares inverts a singular 6x6 system on exactly degenerate geometry
    // (a single plane): the pose turns NaN and Debian's PCL then aborts on an assertion in the
    // kd-tree. The degeneracy is the same at any pose, so it is judged at the guess first.
    const detail::FitEvaluation fit = detail::evaluateFit(
        map, source, guess, config.max_correspondence_distance, config.min_information_ratio);
    if (fit.correspondences >= config.min_correspondences && fit.degenerate) {
      RegistrationResult r;
      r.pose = guess;
      r.termination = Termination::Degenerate;
      r.correspondences = fit.correspondences;
      r.rmse = fit.rmse;
      r.information = fit.information;
      return r;
    }
    return PclIcp::run(*state_, map, source, guess, config);
  }

 private:
  using State = detail::PclState<
      detail::PclExposed<pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal>>,
      pcl::PointNormal>;
  std::shared_ptr<State> state_;
};

/// pcl::GeneralizedIterativeClosestPoint; target covariances computed in prepare().
class PclGicp {
 public:
  static constexpr int kDof = 6;
  PclGicpConfig config;

  PclGicp() = default;
  explicit PclGicp(PclGicpConfig c) : config(c) {}

  template <class Search>
  void prepare(const SpatialMap<Search>& map) {
    state_.reset();
    if (map.empty()) return;
    auto state = std::make_shared<State>();
    state->reg.setCorrespondenceRandomness(config.k_neighbours);
    state->setTarget(detail::toPclXyz(map));
    state->reg.precomputeTargetCovariances();
    state->fingerprint = detail::MapFingerprint(map.points);
    state_ = std::move(state);
  }

  template <class Search>
  RegistrationResult align(const SpatialMap<Search>& map,
                           const std::vector<Eigen::Vector3f>& source, const Pose3& guess) const {
    if (source.empty() || map.empty() || !isFinite(guess)) {
      return detail::invalidPclInput(guess);
    }
    detail::requirePrepared(state_, map, "pcl gicp");
    State& state = *state_;
    detail::toPclSource(source, *state.source);
    // PCL needs k neighbours for every source covariance.
    const std::size_t needed = std::max<std::size_t>(
        {config.min_correspondences, static_cast<std::size_t>(config.k_neighbours), 4});
    if (state.source->size() < needed) {
      RegistrationResult r;
      r.pose = guess;
      r.termination = Termination::TooFewCorrespondences;
      return r;
    }
    auto& reg = state.reg;
    reg.setMaxCorrespondenceDistance(config.max_correspondence_distance);
    reg.setMaximumIterations(config.max_iterations);
    reg.setMaximumOptimizerIterations(config.max_inner_iterations);
    reg.setTransformationEpsilon(config.translation_epsilon);
    reg.setRotationEpsilon(config.rotation_epsilon);
    reg.setInputSource(state.source);
    {
      detail::PclConsoleQuiet quiet;
      reg.align(state.output, guess.matrix().cast<float>());
    }
    // PCL's GICP reports converged both on a small increment and on the iteration limit.
    const Termination t = !reg.hasConverged() ? Termination::TooFewCorrespondences
                          : reg.iterations() >= config.max_iterations ? Termination::MaxIterations
                                                                      : Termination::Converged;
    return detail::finishPcl(map, source, guess, reg.getFinalTransformation(), t, reg.iterations(),
                             config.max_correspondence_distance, config.min_correspondences,
                             config.min_information_ratio);
  }

 private:
  using State = detail::PclState<detail::PclGicpExposed, pcl::PointXYZ>;
  std::shared_ptr<State> state_;
};

/// pcl::NormalDistributionsTransform; the voxel grid of Gaussians is built in prepare().
class PclNdt {
 public:
  static constexpr int kDof = 6;
  PclNdtConfig config;

  PclNdt() = default;
  explicit PclNdt(PclNdtConfig c) : config(c) {}

  template <class Search>
  void prepare(const SpatialMap<Search>& map) {
    state_.reset();
    if (map.empty()) return;
    auto state = std::make_shared<State>();
    state->reg.setResolution(config.resolution);
    state->reg.setMinPointPerVoxel(static_cast<int>(config.min_points_per_cell));
    state->reg.setOulierRatio(config.outlier_ratio);  // sic: PCL 1.13 spelling
    // NDT's setInputTarget builds the voxel grid; the kd-tree PCL's base class would otherwise
    // build over the full target on the first align is handed over built.
    state->setTarget(detail::toPclXyz(map));
    state->fingerprint = detail::MapFingerprint(map.points);
    state_ = std::move(state);
  }

  template <class Search>
  RegistrationResult align(const SpatialMap<Search>& map,
                           const std::vector<Eigen::Vector3f>& source, const Pose3& guess) const {
    if (source.empty() || map.empty() || !isFinite(guess)) {
      return detail::invalidPclInput(guess);
    }
    detail::requirePrepared(state_, map, "pcl ndt");
    State& state = *state_;
    detail::toPclSource(source, *state.source);
    if (state.source->size() < config.min_correspondences || state.source->empty()) {
      RegistrationResult r;
      r.pose = guess;
      r.termination = Termination::TooFewCorrespondences;
      return r;
    }
    auto& reg = state.reg;
    reg.setStepSize(config.step_size);
    reg.setMaximumIterations(config.max_iterations);
    reg.setTransformationEpsilon(config.translation_epsilon * config.translation_epsilon);
    reg.setTransformationRotationEpsilon(std::cos(config.rotation_epsilon));
    reg.setInputSource(state.source);
    {
      detail::PclConsoleQuiet quiet;
      reg.align(state.output, guess.matrix().cast<float>());
    }
    // PCL's NDT also reports converged on the iteration limit.
    const int iterations = reg.getFinalNumIteration();
    const Termination t = !reg.hasConverged()                   ? Termination::TooFewCorrespondences
                          : iterations >= config.max_iterations ? Termination::MaxIterations
                                                                : Termination::Converged;
    return detail::finishPcl(map, source, guess, reg.getFinalTransformation(), t, iterations,
                             config.max_correspondence_distance, config.min_correspondences,
                             config.min_information_ratio);
  }

 private:
  using State = detail::PclState<pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ>,
                                 pcl::PointXYZ>;
  std::shared_ptr<State> state_;
};

}  // namespace drl
