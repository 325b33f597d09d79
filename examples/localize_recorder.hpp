#pragma once
// What drl_localize's two replays (3 DoF laser scans, 6 DoF clouds) do with each update
// besides running it: the trajectory line of an accepted pose (TUM), the diagnostics row
// (CSV), the status count and stage times, the progress line, and at the end the summary.

#include <unistd.h>

#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "drl/core/pose.hpp"
#include "drl/pipeline/map_cache.hpp"
#include "drl/pipeline/update_report.hpp"
#include "drl/replay/tum_trajectory.hpp"
#include "localize_diagnostics.hpp"
#include "program_report.hpp"

namespace drl::examples {

/// A damaged cache, or one that could not be written, is worth a line on stderr as well as in
/// the summary: the next start will be slow again.
inline void warnAboutMapCache(const std::string& program, const MapCacheReport& cache) {
  if (cache.status == MapCacheStatus::RebuiltCorrupt || cache.status == MapCacheStatus::WriteFailed)
    std::fprintf(stderr, "%s: warning: map cache '%s' %s: %s\n", program.c_str(),
                 cache.path.c_str(), toString(cache.status), cache.reason.c_str());
}

/// What a replay feeds, for its messages and its summary.
struct ReplayLabels {
  std::string program;      // message prefix
  const char* inputs;       // "scans" / "clouds"
  const char* input_stage;  // first timing row: "assembly (de-skew)" / "cloud file read"
  const char* update;       // "update (no assembly)" / "update"
  const char* full;         // "scan -> validated pose" / "cloud -> validated pose"
  Diagnostics diagnostics;
};

class ReplayRecorder {
 public:
  /// Opens the outputs (empty path: none); throws cli::BadInput when one cannot be written.
  ReplayRecorder(ReplayLabels labels, std::size_t inputs, bool quiet, const std::string& trajectory,
                 const std::string& diagnostics)
      : labels_(std::move(labels)),
        inputs_(inputs),
        quiet_(quiet),
        progress_(!quiet && isatty(fileno(stderr))),
        trajectory_path_(trajectory),
        diagnostics_path_(diagnostics),
        traj_(cli::openOutput(trajectory)),
        diag_(cli::openOutput(diagnostics)) {
    if (diag_) writeDiagnosticsHeader(diag_.get(), labels_.diagnostics);
  }

  /// Input k could not be used (e.g. outside the transforms' time range).
  void skip(std::size_t k, const char* why) {
    ++skipped_;
    if (!quiet_) {
      std::fprintf(stderr, "\n%s: %s %zu skipped: %s\n", labels_.program.c_str(),
                   labels_.diagnostics == Diagnostics::Planar ? "scan" : "cloud", k, why);
    }
  }

  /// A pose that did not come from an update (the odometry-only baseline): trajectory only.
  void pose(double stamp, const Pose3& pose) {
    ++counts_[Status::Tracking];
    if (traj_) writeTumLine(traj_.get(), {stamp, pose});
  }

  /// Update of input k; `input_ms`: assembly or file read, `full_ms`: raw input to pose.
  void update(std::size_t k, double stamp, const UpdateReport& r, double input_ms, double full_ms) {
    ++counts_[r.status];
    input_ms_.push_back(input_ms);
    filter_ms_.push_back(r.timings.filtering * 1e3);
    reg_ms_.push_back(r.timings.registration * 1e3);
    val_ms_.push_back(r.timings.validation * 1e3);
    total_ms_.push_back(r.timings.total * 1e3);
    full_ms_.push_back(full_ms);
    if (r.map_updated) {
      map_update_ms_.push_back(r.timings.map_update * 1e3);
    } else if (r.timings.map_update > 0.0) {
      ++map_update_skipped_;  // the update step ran: throttled, or nothing to change
    }
    if (traj_ && r.accepted()) writeTumLine(traj_.get(), {stamp, r.pose});
    if (diag_) writeDiagnosticsRow(diag_.get(), labels_.diagnostics, stamp, r, input_ms, full_ms);
    if (progress_ && (k % 10 == 0 || k + 1 == inputs_)) {
      std::fprintf(stderr, "\r[%zu/%zu] %-12s", k + 1, inputs_, toString(r.status));
    }
  }

  /// Ends the progress line and completes the output files; throws drl::Error naming the
  /// file when one could not be written completely.
  void finish() {
    if (progress_) std::fprintf(stderr, "\n");
    cli::closeOutput(traj_, trajectory_path_);
    cli::closeOutput(diag_, diagnostics_path_);
  }

  /// The summary's first lines: updates, skipped inputs, map time and cache, status counts.
  void printCounts(double map_ms, const MapCacheReport& cache, std::optional<double> startup_ms) {
    const int accepted =
        counts_[Status::Tracking] + counts_[Status::Recovered] + counts_[Status::Relocalized];
    const bool planar = labels_.diagnostics == Diagnostics::Planar;
    std::printf("%s: %zu updates from %zu %s (%d skipped), map %s in %.1f ms\n",
                labels_.program.c_str(), total_ms_.size(), inputs_, labels_.inputs, skipped_,
                cache.status == MapCacheStatus::Loaded ? "loaded from its cache" : "built", map_ms);
    if (cache.status != MapCacheStatus::MemoryOnly)
      std::printf("  map cache: %s, %s%s%s\n", toString(cache.status), cache.path.c_str(),
                  cache.reason.empty() ? "" : ": ", cache.reason.c_str());
    if (startup_ms)
      std::printf("  start-up: %.1f ms from main() to the first update's result\n", *startup_ms);
    std::printf("  status: tracking %d, recovered %d, relocalized %d, rejected %d, lost %d",
                counts_[Status::Tracking], counts_[Status::Recovered], counts_[Status::Relocalized],
                counts_[Status::Rejected], counts_[Status::Lost]);
    if (planar) std::printf(", not initialized %d", counts_[Status::NotInitialized]);
    std::printf("; pose for %.1f%% of %s\n", 100.0 * accepted / static_cast<double>(inputs_),
                labels_.inputs);
  }

  /// The summary's time table and peak memory.
  void printTimes() const {
    cli::printTimeHeader();
    cli::printTimeRow(labels_.input_stage, input_ms_);
    cli::printTimeRow("filtering", filter_ms_);
    cli::printTimeRow("registration", reg_ms_);
    cli::printTimeRow("validation", val_ms_);
    cli::printTimeRow(labels_.update, total_ms_);
    cli::printTimeRow(labels_.full, full_ms_);
    if (!map_update_ms_.empty() || map_update_skipped_ > 0) {
      std::printf("  map update: changed the map in %zu updates (%d others left it as it was)\n",
                  map_update_ms_.size(), map_update_skipped_);
      if (!map_update_ms_.empty()) cli::printTimeRow("map update", map_update_ms_);
    }
    std::printf("  peak RSS: %.1f MiB\n", cli::peakRssMiB());
  }

 private:
  ReplayLabels labels_;
  std::size_t inputs_;
  bool quiet_, progress_;
  std::string trajectory_path_, diagnostics_path_;
  cli::OutputFile traj_, diag_;
  std::map<Status, int> counts_;
  int skipped_ = 0;
  int map_update_skipped_ = 0;
  std::vector<double> input_ms_, filter_ms_, reg_ms_, val_ms_, total_ms_, full_ms_;
  std::vector<double> map_update_ms_;  // updates that changed the map
};

}  // namespace drl::examples
