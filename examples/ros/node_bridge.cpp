// drl_node's drl side (C++20): the parameters read as drl_localize (or drl_localize_3d) reads
// them, and drl::PlanarNodeCore (drl/node/planar_node_core.hpp) or drl::SpatialNodeCore
// (spatial_node_core.hpp) doing the work. See node_bridge.hpp.

#include "node_bridge.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <drl/adapters/yaml_config.hpp>
#include <drl/adapters/yaml_occupancy_grid.hpp>
#include <drl/adapters/yaml_spatial_config.hpp>
#include <drl/compiled/configured_planar_localizers.hpp>  // before the node cores use them
#include <drl/compiled/configured_spatial_localizers.hpp>
#include <drl/node/planar_node_core.hpp>
#include <drl/node/spatial_node_core.hpp>
#include <limits>
#include <optional>
#include <string>

#include "../program_options.hpp"  // drl::cli::isPointCloudPath, as drl_localize decides
#ifdef DRL_NODE_HAVE_PCL
#include <drl/adapters/pcl_io.hpp>
#endif

namespace drl_node {

struct Bridge::Impl {
  drl::PlanarPipelineConfig pipeline;
  drl::SpatialPipelineConfig spatial_pipeline;
  drl::NodeConfig node;
  std::size_t lasers = 1;
  std::optional<drl::PlanarNodeCore> core;
  std::optional<drl::SpatialNodeCore> spatial_core;
  std::optional<drl::Pose3> pending_initial;  // until the map is there
  double pending_initial_stamp = std::numeric_limits<double>::quiet_NaN();
  Update update;      // reused
  Grid updated_grid;  // reused
  std::size_t accepted = 0;

  const drl::NodeCounters& counters() const {
    return spatial_core ? spatial_core->counters() : core->counters();
  }
  std::size_t queued() const { return spatial_core ? spatial_core->queued() : core->queued(); }

  void create(const drl::OccupancyGrid& grid) {
    if (core) {
      core->setMap(grid);
      return;
    }
    core.emplace(grid, pipeline, node, lasers);
    if (pending_initial) core->setInitialPose(*pending_initial, pending_initial_stamp);
    pending_initial.reset();
  }
};

namespace {

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

}  // namespace

Bridge::Bridge(const Settings& s) : impl_(std::make_unique<Impl>()) {
  impl_->node = s.node;
  impl_->node.validate();
  impl_->lasers = s.lasers;
  if (drl::cli::isPointCloudPath(s.map_file)) {
    // 6 DoF: drl_localize_3d's parameter sections; the map is there from the start.
    if (!s.config_file.empty()) drl::loadSpatialConfig(s.config_file, impl_->spatial_pipeline);
    if (!s.parameters_yaml.empty())
      drl::loadSpatialConfig(YAML::Load(s.parameters_yaml), s.parameters_origin,
                             impl_->spatial_pipeline);
    if (s.lasers > 1) throw drl::Error("~extra_scan_topics: a 6 DoF node takes one cloud topic");
    if (s.map_cache) impl_->spatial_pipeline.map.cache = *s.map_cache;
    impl_->spatial_pipeline.map.cache =
        drl::mapCachePath(impl_->spatial_pipeline.map.cache, s.map_file);
#ifdef DRL_NODE_HAVE_PCL
    impl_->spatial_core.emplace(drl::loadPointCloudFile(s.map_file), impl_->spatial_pipeline,
                                impl_->node);
    return;
#else
    throw drl::Error("~map_file '" + s.map_file +
                     "': this drl_node was built without PCL (drl::pcl), which reads point maps");
#endif
  }
  if (!s.config_file.empty()) drl::loadPlanarConfig(s.config_file, impl_->pipeline);
  if (!s.parameters_yaml.empty())
    drl::loadPlanarConfig(YAML::Load(s.parameters_yaml), s.parameters_origin, impl_->pipeline);
  if (impl_->pipeline.global.method == drl::PlanarGlobalMethod::Features)
    throw drl::Error(
        "global.method 'features' (PCL descriptors) is only available in drl_localize; use "
        "'branch_and_bound' or 'none'");
  if (s.map_cache) impl_->pipeline.map.cache = *s.map_cache;
  impl_->pipeline.map.cache = drl::mapCachePath(impl_->pipeline.map.cache, s.map_file);
  if (!s.map_file.empty()) {
    const drl::OccupancyGrid grid = drl::loadOccupancyGrid(s.map_file);
    try {
      impl_->create(grid);
    } catch (const drl::Error& e) {  // a map the pipeline refuses (an inverted one): which file
      throw drl::Error("~map_file '" + s.map_file + "': " + e.what());
    }
  }
}

std::string Bridge::mapCacheSummary(bool& warn) const {
  const drl::MapCacheReport* r = impl_->spatial_core ? &impl_->spatial_core->mapCache()
                                 : impl_->core       ? &impl_->core->mapCache()
                                                     : nullptr;
  warn = r && (r->status == drl::MapCacheStatus::RebuiltCorrupt ||
               r->status == drl::MapCacheStatus::WriteFailed);
  if (!r || r->status == drl::MapCacheStatus::MemoryOnly) return "";
  return std::string("map cache ") + drl::toString(r->status) + ": " + r->path +
         (r->reason.empty() ? "" : " (" + r->reason + ")");
}

Bridge::~Bridge() = default;

bool Bridge::spatial() const { return impl_->spatial_core.has_value(); }

bool Bridge::hasMap() const { return impl_->core || impl_->spatial_core; }

void Bridge::setMap(const Grid& g, const std::string& source) {
  if (spatial()) throw drl::Error(source + ": a 6 DoF node localizes in its point map");
  if (g.width == 0 || g.height == 0 ||
      g.cells.size() != static_cast<std::size_t>(g.width) * g.height)
    throw drl::Error(source + ": " + std::to_string(g.width) + " x " + std::to_string(g.height) +
                     " cells but " + std::to_string(g.cells.size()) + " values");
  if (!(g.resolution > 0.0) || !std::isfinite(g.resolution))
    throw drl::Error(source + ": the resolution must be positive");
  if (!drl::isFinite(g.origin)) throw drl::Error(source + ": the origin is not finite");
  drl::OccupancyGrid grid;
  grid.resolution = g.resolution;
  grid.origin = drl::toPose2(g.origin);
  grid.width = static_cast<int>(g.width);
  grid.height = static_cast<int>(g.height);
  grid.cells = g.cells;
  for (const std::int8_t c : grid.cells)
    if (c < -1 || c > 100) throw drl::Error(source + ": cell values must be -1 or 0..100");
  try {
    impl_->create(grid);
  } catch (const drl::Error& e) {  // a map the pipeline refuses (an inverted one): from where
    throw drl::Error(source + ": " + e.what());
  }
}

bool Bridge::addTransform(const std::string& parent, const std::string& child, double stamp,
                          const Transform& t, bool is_static) {
  if (impl_->spatial_core)
    return impl_->spatial_core->addTransform(parent, child, stamp, t, is_static);
  if (!impl_->core) return false;
  return impl_->core->addTransform(parent, child, stamp, t, is_static);
}

void Bridge::setInitialPose(const Transform& base_in_map, double stamp) {
  const double at = stamp > 0.0 ? stamp : std::numeric_limits<double>::quiet_NaN();
  if (impl_->spatial_core) {
    impl_->spatial_core->setInitialPose(base_in_map, at);
  } else if (impl_->core) {
    impl_->core->setInitialPose(base_in_map, at);
  } else {
    if (!drl::isFinite(base_in_map)) throw drl::Error("the initial pose is not finite");
    impl_->pending_initial = base_in_map;
    impl_->pending_initial_stamp = at;
  }
}

void Bridge::addScan(std::size_t laser, const Scan& scan, double arrival) {
  if (impl_->core) impl_->core->addScan(laser, scan, arrival);
}

void Bridge::addCloud(const Cloud& c, double arrival) {
  if (!impl_->spatial_core) throw drl::Error("a 3 DoF node takes laser scans, not clouds");
  impl_->spatial_core->addCloud(c.stamp, c.frame_id, c.points, arrival);
}

void Bridge::process(const std::function<void(const Update&)>& publish) {
  if (!hasMap()) return;
  Impl& im = *impl_;
  const auto convert = [&](const drl::NodeUpdate& u) {
    const drl::UpdateReport& r = u.report;
    Update& out = im.update;
    out.stamp = r.stamp;
    out.accepted = r.accepted();
    if (out.accepted) ++im.accepted;
    out.status = drl::toString(r.status);
    out.stage = drl::toString(r.stage);
    out.level = r.accepted() ? 0 : r.status == drl::Status::Lost ? 2 : 1;
    out.pose = r.pose;
    out.covariance = r.covariance;
    out.has_map_to_odom = u.map_to_odom.has_value();
    if (u.map_to_odom) out.map_to_odom = *u.map_to_odom;
    out.map_to_odom_stamp = u.map_to_odom_stamp;
    out.global_ran = r.global.ran;
    out.hypotheses.clear();
    for (std::uint32_t k = 0; k < r.global.reported; ++k)
      out.hypotheses.push_back(r.global.hypotheses[k].pose);
    out.arrival = u.arrival;
    out.update_seconds = r.timings.total;
    out.updated_grid = nullptr;
    if (u.updated_grid) {
      const drl::OccupancyGrid& g = *u.updated_grid;
      im.updated_grid.resolution = g.resolution;
      im.updated_grid.origin = drl::toPose3(g.origin);
      im.updated_grid.width = static_cast<std::uint32_t>(g.width);
      im.updated_grid.height = static_cast<std::uint32_t>(g.height);
      im.updated_grid.cells = g.cells;
      out.updated_grid = &im.updated_grid;
    }
    out.updated_points = u.updated_cloud ? &u.updated_cloud->points : nullptr;
    const drl::NodeCounters& c = im.counters();
    out.diagnostics = {
        {"stage", out.stage},
        {"reject reasons", drl::rejectReasonsToString(r.validation.reasons)},
        {"inlier ratio", number(r.validation.inlier_ratio)},
        {"inlier rmse (m)", number(r.validation.inlier_rmse)},
        {"angular coverage", number(r.validation.inlier_angular_coverage)},
        {"free-space violations", number(r.validation.free_space_violation_ratio)},
        {"points in / used",
         std::to_string(r.points_in) + " / " + std::to_string(r.points_filtered)},
        {"time filtering (ms)", number(r.timings.filtering * 1e3)},
        {"time registration (ms)", number(r.timings.registration * 1e3)},
        {"time validation (ms)", number(r.timings.validation * 1e3)},
        {"time global (ms)", number(r.timings.global * 1e3)},
        {"time map update (ms)", number(r.timings.map_update * 1e3)},
        {"time update (ms)", number(r.timings.total * 1e3)},
        {"scans processed", std::to_string(c.scans_processed)},
        {"scans dropped", std::to_string(c.scans_dropped_uncovered + c.scans_dropped_queue_full)},
        {"scans queued", std::to_string(im.queued())},
        {"maps published", std::to_string(c.maps_published)},
        {"clock resets", std::to_string(c.clock_resets)},
        {"inputs dropped at clock resets", std::to_string(c.inputs_dropped_clock_reset)},
        {"last problem", c.last_problem}};
    publish(out);
  };
  if (im.spatial_core)
    im.spatial_core->process(convert);
  else
    im.core->process(convert);
}

Summary Bridge::summary() const {
  Summary s;
  if (!hasMap()) return s;
  const drl::NodeCounters& c = impl_->counters();
  s.processed = c.scans_processed;
  s.accepted = impl_->accepted;
  s.dropped_uncovered = c.scans_dropped_uncovered;
  s.dropped_queue_full = c.scans_dropped_queue_full;
  s.invalid_scans = c.scans_invalid;
  s.queued = impl_->queued();
  s.last_problem = c.last_problem;
  return s;
}

const std::string& Bridge::lastProblem() const {
  static const std::string none;
  return hasMap() ? impl_->counters().last_problem : none;
}

std::string Bridge::globalMethod() const {
  if (spatial()) return "none (6 DoF: the initial pose is needed)";
  return impl_->pipeline.global.method == drl::PlanarGlobalMethod::None ? "none"
                                                                        : "branch_and_bound";
}

}  // namespace drl_node
