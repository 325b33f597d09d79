#pragma once
// Time-indexed transform tree, like tf2's buffer but without ROS: each frame has one parent and
// a time-sorted history of parent <- child transforms (or one static transform). Lookups walk
// the chain to the common ancestor, interpolating every edge at the requested time (linear
// translation, slerp rotation). A time outside an edge's recorded range is an error
// (drl::TransformError naming the edge and the range), never a silent extrapolation.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <sstream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"

namespace drl {

using FrameId = std::int32_t;

class TransformBuffer {
 public:
  /// Extra time (s) beyond an edge's first/last sample that is still answered by holding the
  /// end sample. Default 0: strictly no extrapolation.
  double tolerance = 0.0;

  /// Registers a static parent <- child transform (valid at every time).
  void setStatic(const std::string& parent, const std::string& child, const Pose3& t);

  /// Adds a time-stamped parent <- child transform sample. Out-of-order samples are inserted
  /// in order; a non-finite transform or stamp is rejected with an error. A child that was
  /// attached to another parent is re-attached (its old history is dropped), as a moving
  /// frame in tf2 would be.
  void add(const std::string& parent, const std::string& child, double stamp, const Pose3& t);

  /// Transform that maps points expressed in `source` at `time` into `target` at `time`.
  Pose3 lookup(const std::string& target, const std::string& source, double time) const {
    return lookup(frameId(target), frameId(source), time);
  }
  Pose3 lookup(FrameId target, FrameId source, double time) const;

  /// Time-travel lookup through a fixed frame (tf2's advanced API): maps points expressed in
  /// `source` at `source_time` into `target` at `target_time`, assuming `fixed` does not move.
  /// This is what per-beam de-skewing needs.
  Pose3 lookup(FrameId target, double target_time, FrameId source, double source_time,
               FrameId fixed) const {
    return lookup(target, fixed, target_time) * lookup(fixed, source, source_time);
  }

  bool canTransform(FrameId target, FrameId source, double time) const noexcept;

  /// Id of a known frame; throws drl::TransformError for an unknown one.
  FrameId frameId(const std::string& name) const;
  bool hasFrame(const std::string& name) const { return ids_.count(normalize(name)) != 0; }
  const std::string& frameName(FrameId id) const { return frames_.at(id).name; }
  std::size_t frameCount() const { return frames_.size(); }

  /// First and last sample time of the edge parent <- `child` (static edges: +-infinity).
  std::pair<double, double> timeRange(const std::string& child) const;

  /// Drops the samples no lookup at `time` or later needs: each moving edge keeps its last
  /// sample at or before `time` (the left end of an interpolation) and everything after it.
  /// A long-running node calls this so its history stays bounded (drl/node/).
  void forgetBefore(double time);
  /// Forgets every sample of the non-static edges (the clock was reset: the old timeline's
  /// samples would be interpolated with the new one's); static edges are kept.
  void forgetDynamic() noexcept {
    for (Frame& f : frames_)
      if (!f.is_static) f.samples.clear();
  }

  /// Frames are compared without a leading '/', as ROS 1 bags mix both spellings.
  static std::string normalize(const std::string& name) {
    return (!name.empty() && name.front() == '/') ? name.substr(1) : name;
  }

 private:
  struct Sample {
    double stamp;
    Eigen::Vector3d translation;
    Eigen::Quaterniond rotation;
  };
  struct Frame {
    std::string name;
    FrameId parent = -1;
    bool is_static = false;
    std::vector<Sample> samples;  // sorted by stamp; one element for static edges
  };

  FrameId idFor(const std::string& name);
  void attach(FrameId child, FrameId parent, bool is_static);
  Pose3 edge(const Frame& f, double time) const;
  // Transform root <- frame along the chain, and the chain of ids from the frame to the root.
  void chainToRoot(FrameId f, std::vector<FrameId>& chain) const;

  std::vector<Frame> frames_;
  std::unordered_map<std::string, FrameId> ids_;
};

// ---------------------------------------------------------------------------------------------

inline FrameId TransformBuffer::idFor(const std::string& raw) {
  // Known frames are found without a copy (every add() of a running node names two); only a
  // new frame or a name with a leading '/' makes the normalised copy.
  if (!raw.empty() && raw.front() != '/')
    if (auto it = ids_.find(raw); it != ids_.end()) return it->second;
  const std::string name = normalize(raw);
  if (name.empty()) throw TransformError("transform buffer: empty frame name");
  auto it = ids_.find(name);
  if (it != ids_.end()) return it->second;
  const auto id = static_cast<FrameId>(frames_.size());
  frames_.push_back(Frame{name, -1, false, {}});
  ids_.emplace(name, id);
  return id;
}

inline FrameId TransformBuffer::frameId(const std::string& raw) const {
  // Only names with a leading '/' need the normalised copy: the per-scan lookups of ordinary
  // names must not allocate.
  auto it = (!raw.empty() && raw.front() == '/') ? ids_.find(normalize(raw)) : ids_.find(raw);
  if (it == ids_.end()) throw TransformError("transform buffer: unknown frame '" + raw + "'");
  return it->second;
}

inline void TransformBuffer::attach(FrameId child, FrameId parent, bool is_static) {
  if (child == parent) {
    throw TransformError("transform buffer: frame '" + frames_[child].name +
                         "' cannot be its own parent");
  }
  // Refuse cycles: walking up from the new parent must not reach the child.
  for (FrameId f = parent; f >= 0; f = frames_[f].parent) {
    if (f == child) {
      throw TransformError("transform buffer: '" + frames_[parent].name + "' <- '" +
                           frames_[child].name + "' would create a cycle");
    }
  }
  Frame& c = frames_[child];
  if (c.parent != parent || c.is_static != is_static) c.samples.clear();
  c.parent = parent;
  c.is_static = is_static;
}

inline void TransformBuffer::setStatic(const std::string& parent, const std::string& child,
                                       const Pose3& t) {
  if (!isFinite(t))
    throw TransformError("transform buffer: non-finite static transform " + parent + " <- " +
                         child);
  const FrameId p = idFor(parent);
  const FrameId c = idFor(child);
  attach(c, p, true);
  frames_[c].samples.assign(
      1, Sample{0.0, t.translation(), Eigen::Quaterniond(t.linear()).normalized()});
}

inline void TransformBuffer::add(const std::string& parent, const std::string& child, double stamp,
                                 const Pose3& t) {
  if (!std::isfinite(stamp) || !isFinite(t)) {
    throw TransformError("transform buffer: non-finite transform or stamp for " + parent + " <- " +
                         child);
  }
  const FrameId p = idFor(parent);
  const FrameId c = idFor(child);
  attach(c, p, false);
  auto& s = frames_[c].samples;
  Sample sample{stamp, t.translation(), Eigen::Quaterniond(t.linear()).normalized()};
  if (s.empty() || s.back().stamp < stamp) {
    s.push_back(sample);
    return;
  }
  auto it = std::lower_bound(s.begin(), s.end(), stamp,
                             [](const Sample& a, double v) { return a.stamp < v; });
  if (it != s.end() && it->stamp == stamp) {
    *it = sample;  // same stamp again: the newer message wins
  } else {
    s.insert(it, sample);
  }
}

inline Pose3 TransformBuffer::edge(const Frame& f, double time) const {
  const auto& s = f.samples;
  if (s.empty()) {
    throw TransformError("transform buffer: no transform recorded for '" + f.name + "'");
  }
  if (f.is_static) return makePose3(s.front().translation, s.front().rotation);
  const std::string& parent = frames_[f.parent].name;
  if (time < s.front().stamp - tolerance || time > s.back().stamp + tolerance ||
      !std::isfinite(time)) {
    std::ostringstream msg;
    msg.precision(15);
    msg << "transform buffer: '" << parent << "' <- '" << f.name << "' requested at t = " << time
        << " s, outside its recorded range [" << s.front().stamp << ", " << s.back().stamp << "] s";
    throw TransformError(msg.str());
  }
  if (time <= s.front().stamp) return makePose3(s.front().translation, s.front().rotation);
  if (time >= s.back().stamp) return makePose3(s.back().translation, s.back().rotation);
  auto hi = std::upper_bound(s.begin(), s.end(), time,
                             [](double v, const Sample& a) { return v < a.stamp; });
  auto lo = hi - 1;
  const double alpha = (time - lo->stamp) / (hi->stamp - lo->stamp);
  return makePose3((1.0 - alpha) * lo->translation + alpha * hi->translation,
                   lo->rotation.slerp(alpha, hi->rotation));
}

inline void TransformBuffer::chainToRoot(FrameId f, std::vector<FrameId>& chain) const {
  chain.clear();
  for (; f >= 0; f = frames_[f].parent) chain.push_back(f);
}

inline Pose3 TransformBuffer::lookup(FrameId target, FrameId source, double time) const {
  if (target < 0 || source < 0 || target >= static_cast<FrameId>(frames_.size()) ||
      source >= static_cast<FrameId>(frames_.size())) {
    throw TransformError("transform buffer: invalid frame id");
  }
  if (target == source) return Pose3::Identity();
  // Chains are short (a handful of frames), so a linear scan for the common ancestor is the
  // fastest option and needs no allocation beyond these two small vectors.
  thread_local std::vector<FrameId> up_source, up_target;
  chainToRoot(source, up_source);
  chainToRoot(target, up_target);
  FrameId common = -1;
  std::size_t is = 0, it = 0;
  for (is = 0; is < up_source.size() && common < 0; ++is) {
    for (it = 0; it < up_target.size(); ++it) {
      if (up_source[is] == up_target[it]) {
        common = up_source[is];
        break;
      }
    }
  }
  if (common < 0) {
    throw TransformError("transform buffer: frames '" + frames_[target].name + "' and '" +
                         frames_[source].name + "' are not connected");
  }
  --is;  // index of the common frame in up_source
  Pose3 common_from_source = Pose3::Identity();
  for (std::size_t k = 0; k < is; ++k)
    common_from_source = edge(frames_[up_source[k]], time) * common_from_source;
  Pose3 common_from_target = Pose3::Identity();
  for (std::size_t k = 0; k < it; ++k)
    common_from_target = edge(frames_[up_target[k]], time) * common_from_target;
  return common_from_target.inverse(Eigen::Isometry) * common_from_source;
}

inline bool TransformBuffer::canTransform(FrameId target, FrameId source,
                                          double time) const noexcept {
  try {
    (void)lookup(target, source, time);
    return true;
  } catch (const Error&) {
    return false;
  }
}

inline void TransformBuffer::forgetBefore(double time) {
  for (Frame& f : frames_) {
    if (f.is_static || f.samples.size() < 2) continue;
    const auto after = std::upper_bound(f.samples.begin(), f.samples.end(), time,
                                        [](double t, const Sample& s) { return t < s.stamp; });
    if (after - f.samples.begin() > 1) f.samples.erase(f.samples.begin(), std::prev(after));
  }
}

inline std::pair<double, double> TransformBuffer::timeRange(const std::string& child) const {
  const Frame& f = frames_.at(frameId(child));
  if (f.is_static) return {-INFINITY, INFINITY};
  if (f.samples.empty())
    throw TransformError("transform buffer: no transform recorded for '" + child + "'");
  return {f.samples.front().stamp, f.samples.back().stamp};
}

}  // namespace drl
