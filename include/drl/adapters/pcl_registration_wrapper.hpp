#pragma once
// The one wrapper turning a PCL registration class into a drl registration policy with drl's
// interface (prepare(map), align(map, source, guess) -> RegistrationResult), to compare like for
// like with Icp3, Gicp and Ndt3. The PCL side of each method is a small policy in its own header,
// so a user includes (and compiles: pcl/registration headers cost 16-34 s per translation unit)
// only the one it uses:
//   drl/adapters/pcl_icp.hpp                 PclIcp              pcl::IterativeClosestPoint
//   drl/adapters/pcl_icp_point_to_plane.hpp  PclIcpPointToPlane  ...WithNormals (map normals)
//   drl/adapters/pcl_gicp.hpp                PclGicp             GeneralizedIterativeClosestPoint
//   drl/adapters/pcl_ndt.hpp                 PclNdt              NormalDistributionsTransform
// prepare(map) sets the PCL target up once: target cloud, its kd-tree (handed over with
// force_no_recompute so PCL never rebuilds it) and what the policy precomputes (GICP's target
// covariances, NDT's voxel grid). align() only converts the source and runs PCL. The result is
// filled the drl way from the map's own search structure at the final pose (correspondences,
// rmse and information as in detail::evaluateFit: point-to-plane when the map has normals,
// point-to-point otherwise), so Degenerate is judged like drl's policies (only with map
// normals); PCL's termination reasons map onto drl's where PCL reports them.
//
// The PCL objects are held by shared_ptr: copies of a policy share the prepared target and the
// PCL object, and align() (const) runs that object, so one policy (or its copies) must not align
// from two threads at once.
//
// A policy P provides: Config (with max_correspondence_distance, min_correspondences,
// min_information_ratio), Point, Reg (the PCL class), kName, kNeedsNormals,
// minSource(const Config&), configure(Reg&, const Config&), iterations(Reg&),
// termination(Reg&, const Config&, int iterations); optionally the target hooks
// beforeTarget(Reg&, const Config&) and afterTarget(Reg&) (what to set before the target cloud,
// what to precompute after it), and precheck(map, source, guess, config) ->
// std::optional<RegistrationResult>.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "drl/adapters/pcl_console_quiet.hpp"
#include "drl/core/configured.hpp"
#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/registration/fit_evaluation.hpp"
#include "drl/registration/map_key.hpp"
#include "drl/registration/registration_result.hpp"
#include "drl/search/spatial_map.hpp"

namespace drl {

namespace detail {

/// The iteration limit and the increments below which a PCL registration stops, for the classes
/// that take them as PCL's ICP does (the squared translation, the cosine of the rotation).
template <class Reg, class Config>
void setIcpStyleStopping(Reg& reg, const Config& c) {
  reg.setMaximumIterations(c.max_iterations);
  reg.setTransformationEpsilon(c.translation_epsilon * c.translation_epsilon);
  reg.setTransformationRotationEpsilon(std::cos(c.rotation_epsilon));
}

/// termination() for the policies whose PCL class reports converged on the iteration limit too
/// (GICP, NDT): only the iteration count tells the two apart.
struct TerminationFromConvergedFlag {
  template <class Reg, class Config>
  static Termination termination(Reg& reg, const Config& c, int iterations) {
    return !reg.hasConverged()              ? Termination::TooFewCorrespondences
           : iterations >= c.max_iterations ? Termination::MaxIterations
                                            : Termination::Converged;
  }
};

/// The map as a PCL target cloud (with its normals for pcl::PointNormal).
template <class P, class Search>
typename pcl::PointCloud<P>::Ptr toPclTarget(const SpatialMap<Search>& map) {
  auto cloud = std::make_shared<pcl::PointCloud<P>>();
  cloud->reserve(map.points.size());
  for (std::size_t i = 0; i < map.points.size(); ++i) {
    P q;
    q.x = map.points[i].x();
    q.y = map.points[i].y();
    q.z = map.points[i].z();
    if constexpr (requires { q.normal_x; }) {
      q.normal_x = map.normals[i].x();
      q.normal_y = map.normals[i].y();
      q.normal_z = map.normals[i].z();
      q.curvature = 0.0f;
    }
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

/// Gives access to the iteration count PCL keeps protected.
template <class Base>
struct PclExposed : Base {
  int iterations() const { return this->nr_iterations_; }
};

/// A PCL object with its target prepared once.
template <class Reg, class Point>
struct PclState {
  Reg reg;
  typename pcl::PointCloud<Point>::Ptr target;
  typename pcl::search::KdTree<Point>::Ptr tree;
  typename pcl::PointCloud<Point>::Ptr source = std::make_shared<pcl::PointCloud<Point>>();
  pcl::PointCloud<Point> output;
  MapKey key;

  void setTarget(typename pcl::PointCloud<Point>::Ptr cloud) {
    target = std::move(cloud);
    tree = std::make_shared<pcl::search::KdTree<Point>>();
    tree->setInputCloud(target);
    reg.setInputTarget(target);
    reg.setSearchMethodTarget(tree, true);  // built here, never again per align
  }
};

inline RegistrationResult invalidPclInput(const Pose3& guess) {
  RegistrationResult r;
  r.pose = isFinite(guess) ? guess : Pose3::Identity();
  return r;  // InvalidInput
}

}  // namespace detail

template <class Policy>
class PclRegistration : public Configured<typename Policy::Config> {
 public:
  using Config = typename Policy::Config;
  using Configured<Config>::Configured;
  using Configured<Config>::config;  // a dependent base: named here for the members below

  template <class Search>
  void prepare(const SpatialMap<Search>& map) {
    state_.reset();
    if (map.empty() || (Policy::kNeedsNormals && !map.hasNormals())) return;
    auto state = std::make_shared<State>();
    if constexpr (requires { Policy::beforeTarget(state->reg, config); }) {
      Policy::beforeTarget(state->reg, config);
    }
    state->setTarget(detail::toPclTarget<typename Policy::Point>(map));
    if constexpr (requires { Policy::afterTarget(state->reg); }) Policy::afterTarget(state->reg);
    state->key = detail::MapKey::of(map);
    state_ = std::move(state);
  }

  /// Throws drl::Error when prepare(map) was not called for `map`.
  template <class Search>
  RegistrationResult align(const SpatialMap<Search>& map,
                           const std::vector<Eigen::Vector3f>& source, const Pose3& guess) const {
    if (source.empty() || map.empty() || (Policy::kNeedsNormals && !map.hasNormals()) ||
        !isFinite(guess)) {
      return detail::invalidPclInput(guess);
    }
    if (!state_ || !state_->key.matches(map)) {
      throw Error(std::string(Policy::kName) + ": prepare(map) was not called for this map");
    }
    if constexpr (requires { Policy::precheck(map, source, guess, config); }) {
      if (std::optional<RegistrationResult> r = Policy::precheck(map, source, guess, config)) {
        return *r;
      }
    }
    State& state = *state_;
    detail::toPclSource(source, *state.source);
    if (state.source->size() < Policy::minSource(config)) {
      RegistrationResult r;
      r.pose = guess;
      r.termination = Termination::TooFewCorrespondences;
      return r;
    }
    auto& reg = state.reg;
    Policy::configure(reg, config);
    reg.setInputSource(state.source);
    {
      detail::PclConsoleQuiet quiet;  // failures come back as a Termination instead
      reg.align(state.output, guess.matrix().cast<float>());
    }
    const int iterations = Policy::iterations(reg);
    return detail::finishPcl(map, source, guess, reg.getFinalTransformation(),
                             Policy::termination(reg, config, iterations), iterations,
                             config.max_correspondence_distance, config.min_correspondences,
                             config.min_information_ratio);
  }

 private:
  using State = detail::PclState<typename Policy::Reg, typename Policy::Point>;
  std::shared_ptr<State> state_;
};

}  // namespace drl
