// Scan replay (tools/include/drl/replay/scan_replay.hpp).
#include "drl/replay/scan_replay.hpp"

#include <string>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"

namespace drl {

ScanReplay::ScanReplay(const Dataset& data, std::vector<std::string> topics,
                       ScanAssemblyConfig assembly)
    : assembler_(assembly) {
  data.fillTransformBuffer(tf_);
  for (const char* which : {"target", "fixed"}) {
    const std::string& f = which[0] == 't' ? assembly.target_frame : assembly.fixed_frame;
    if (!tf_.hasFrame(f)) throw Error("dataset has no frame '" + f + "' (the " + which + " frame)");
  }
  if (topics.empty()) throw Error("scan replay: no scan topic given");
  for (const auto& t : topics) {
    auto it = data.scans.find(t);
    if (it == data.scans.end()) {
      std::string known;
      for (const auto& [name, s] : data.scans) known += " " + name;
      throw Error("dataset has no scan topic '" + t + "' (it has:" + known + ")");
    }
    streams_.push_back(&it->second);
  }
  cursor_.assign(streams_.size(), 0);
  base_ = tf_.frameId(assembly.target_frame);
  odom_ = tf_.frameId(assembly.fixed_frame);
}

ReplayInput ScanReplay::input(std::size_t k) {
  const LaserScan& s = scan(k);
  ReplayInput in;
  others_.clear();
  for (std::size_t j = 1; j < streams_.size(); ++j) {
    const auto& other = *streams_[j];
    while (cursor_[j] + 1 < other.size() && other[cursor_[j] + 1].stamp <= s.stamp) ++cursor_[j];
    others_.push_back(other.empty() ? nullptr : &other[cursor_[j]]);
  }
  in.stamp = assembler_.assembleMerged(s, others_, merge_window, tf_, cloud_, &no_return_);
  in.odometry = tf_.lookup(odom_, base_, in.stamp);
  in.cloud = &cloud_;
  in.no_return_ends = &no_return_;
  return in;
}

}  // namespace drl
