// drl_evaluate: compares an estimated TUM trajectory with a ground truth, the way the DRL paper
// reports localization accuracy (translation and rotation error, mean and standard deviation
// over all pose updates), and writes a summary, optional JSON / per-pose CSV and a PNG figure.
// Exit codes: 0 success, 2 bad input or usage (the message names the file or the problem),
// 1 unexpected internal failure. See docs/evaluation.md.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "drl/adapters/yaml_occupancy_grid.hpp"
#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/eval/covariance_csv.hpp"
#include "drl/eval/evaluation_plot.hpp"
#include "drl/eval/pose_consistency.hpp"
#include "drl/eval/trajectory_evaluation.hpp"
#include "drl/replay/tum_trajectory.hpp"
#include "program_options.hpp"
#include "program_report.hpp"

namespace {

constexpr int kExitBadInput = 2;

const char* const kDescription =
    R"(Compares an estimated trajectory (TUM format "t x y z qx qy qz qw", one pose per
accepted sensor update, stamped with the time the pose refers to) with a ground truth.
Exit codes: 0 success, 2 bad input or usage, 1 internal failure.)";

struct Arguments {
  std::string estimate_file;
  std::string ground_truth_file;
  drl::eval::EvaluationOptions options;
  std::string json_file;
  std::string csv_file;
  std::string plot_file;
  std::string map_file;
  std::string title;
  std::string covariance_file;
};

/// The reported covariances against the actual errors (--covariances).
struct Consistency {
  drl::eval::NeesSummary nees;
  std::size_t without_covariance = 0;  // scored estimates with no row or a singular covariance
  // Per axis (x y z roll pitch yaw): sums of the squared error and of the reported variance.
  double squared_error[6] = {};
  double variance[6] = {};
};

/// Accepts a finite number; with `positive`, only one above zero.
CLI::Validator finiteNumber(bool positive) {
  return CLI::Validator(
      [positive](std::string& text) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v)) {
          return "'" + text + "' is not a number";
        }
        if (positive && !(v > 0.0)) return "must be positive";
        return {};
      },
      positive ? "POSITIVE" : "NUMBER");
}

/// The command line of drl_evaluate; `a` receives the values when app.parse succeeds.
void defineOptions(CLI::App& app, Arguments& a) {
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("ESTIMATE", a.estimate_file, "estimated trajectory (TUM)")->required();
  app.add_option("GROUND_TRUTH", a.ground_truth_file, "ground truth (TUM)")->required();
  app.add_option_function<std::string>(
         "--mode",
         [&a](const std::string& m) {
           a.options.mode =
               m == "6dof" ? drl::eval::ErrorMode::Full6Dof : drl::eval::ErrorMode::Planar3Dof;
         },
         "3dof (default): xy distance and |shortest yaw difference|;\n"
         "6dof: 3D distance and the angle of R_gt^T * R_est")
      ->check(CLI::IsMember({"3dof", "6dof"}));
  drl::cli::addParsed(
      app, "--gt-correction", a.options.gt_correction, drl::eval::parsePose,
      "\"x y yaw\" or \"x y z roll pitch yaw\": T_corr (m, rad); ground truth is mapped as\n"
      "pose_in_map = T_corr^-1 * pose_gt")
      ->type_name("POSE");
  app.add_option("--gt-time-offset", a.options.gt_time_offset,
                 "an estimate stamped t is compared with the ground truth interpolated at\n"
                 "t + S (s; Jarvis dataset: -0.135)")
      ->type_name("S")
      ->check(finiteNumber(false));
  app.add_option("--max-gt-gap", a.options.max_gt_gap,
                 "estimates between ground-truth samples more than S apart are not scored\n"
                 "(default 0.5 s)")
      ->type_name("S")
      ->check(finiteNumber(true));
  app.add_flag("--align", a.options.align,
               "fit the rigid transform ground truth -> estimate (SE(2) in 3dof, SE(3) in\n"
               "6dof; Umeyama/Horn, no scale), for a ground truth in an unknown frame");
  app.add_option("--search-time-offset", a.options.search_time_offset,
                 "also search the time offset in [S - MAX, S + MAX] minimising the\n"
                 "translation RMSE (after alignment when --align is given)")
      ->type_name("MAX")
      ->check(finiteNumber(true));
  app.add_option_function<std::size_t>(
         "--sensor-updates", [&a](std::size_t n) { a.options.sensor_updates = n; },
         "sensor scans offered to the localizer: prints coverage = estimates / N")
      ->type_name("N")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000000000000}));
  app.add_option("--json", a.json_file, "write the summary as JSON")->type_name("FILE");
  app.add_option("--errors-csv", a.csv_file, "write per-estimate errors as CSV")->type_name("FILE");
  app.add_option("--plot", a.plot_file,
                 "write a figure: paths in the xy plane and errors over time (python3 with\n"
                 "matplotlib draws it: scripts/plot_evaluation.py)")
      ->type_name("FILE.png");
  app.add_option("--map", a.map_file,
                 "ROS map_server occupancy grid drawn under the paths (--plot)")
      ->type_name("FILE.yaml");
  app.add_option("--title", a.title, "figure title (default: the two file names)")
      ->type_name("TEXT");
  app.add_option("--covariances", a.covariance_file,
                 "drl_localize's --diagnostics CSV of the same run: checks its pose covariances\n"
                 "against the errors (NEES, and the factor the covariance is too small by)")
      ->type_name("FILE.csv");
}

/// NEES of every scored estimate that has a covariance row (matched by stamp).
Consistency checkConsistency(const Arguments& a, const drl::eval::EvaluationResult& r) {
  std::vector<drl::eval::StampedCovariance> rows = drl::eval::readCovarianceCsv(a.covariance_file);
  std::stable_sort(rows.begin(), rows.end(),
                   [](const auto& x, const auto& y) { return x.stamp < y.stamp; });
  const bool planar = a.options.mode == drl::eval::ErrorMode::Planar3Dof;
  constexpr int kPlanarAxes[3] = {0, 1, 5};
  constexpr int kAllAxes[6] = {0, 1, 2, 3, 4, 5};
  Consistency c;
  c.nees.dimension = planar ? 3 : 6;
  for (const drl::eval::PoseError& e : r.errors) {
    const drl::eval::StampedCovariance* row = drl::eval::covarianceAt(rows, e.stamp);
    const std::optional<double> v =
        !row     ? std::nullopt
        : planar ? drl::eval::nees(e.estimate, row->covariance, e.ground_truth, kPlanarAxes)
                 : drl::eval::nees(e.estimate, row->covariance, e.ground_truth, kAllAxes);
    if (!v) {
      ++c.without_covariance;
      continue;
    }
    c.nees.add(*v);
    const Eigen::Matrix<double, 6, 1> error = drl::eval::leftError(e.estimate, e.ground_truth);
    for (int i = 0; i < 6; ++i) {
      c.squared_error[i] += error(i) * error(i);
      c.variance[i] += row->covariance(i, i);
    }
  }
  if (c.nees.count == 0)
    throw drl::Error("'" + a.covariance_file + "' has no usable covariance for any of the " +
                     std::to_string(r.scored) + " scored estimates (not the same run?)");
  return c;
}

void printConsistency(const Consistency& c) {
  static const char* const kAxes[6] = {"x (mm)",     "y (mm)",      "z (mm)",
                                       "roll (deg)", "pitch (deg)", "yaw (deg)"};
  const bool planar = c.nees.dimension == 3;
  std::printf("\n  %-18s %14s %14s\n", "axis", "error rms", "reported sigma");
  for (int i = 0; i < 6; ++i) {
    if (planar && (i == 2 || i == 3 || i == 4)) continue;
    const double unit = i < 3 ? 1000.0 : 180.0 / std::numbers::pi;
    const double n = static_cast<double>(c.nees.count);
    std::printf("  %-18s %14.4f %14.4f\n", kAxes[i], std::sqrt(c.squared_error[i] / n) * unit,
                std::sqrt(c.variance[i] / n) * unit);
  }
  std::printf(
      "\ncovariance:    NEES mean %.3f over %zu estimates (%zu without a covariance); a\n"
      "               consistent covariance gives [%.3f, %.3f] (95 %%, chi-square, %d DoF):\n"
      "               the covariance is %.2f times too %s\n",
      c.nees.mean(), c.nees.count, c.without_covariance, c.nees.lowerBound(), c.nees.upperBound(),
      c.nees.dimension,
      c.nees.overconfidence() >= 1.0 ? c.nees.overconfidence() : 1.0 / c.nees.overconfidence(),
      c.nees.overconfidence() >= 1.0 ? "small" : "large");
}

drl::Trajectory readTrajectory(const std::string& path, const char* what) {
  if (!std::filesystem::exists(path)) {
    throw drl::Error(std::string(what) + " file '" + path + "' does not exist");
  }
  drl::Trajectory t = drl::readTumTrajectory(path);
  if (t.empty()) throw drl::Error(std::string(what) + " file '" + path + "' contains no poses");
  return t;
}

/// x y z roll pitch yaw of a pose, ZYX Euler angles (the makePose3 convention).
std::vector<double> xyzrpy(const drl::Pose3& p) {
  const Eigen::Matrix3d& r = p.linear();
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  const Eigen::Vector3d& t = p.translation();
  // + 0.0 turns -0 into 0, which would otherwise be printed as "-0".
  return {t.x() + 0.0, t.y() + 0.0, t.z() + 0.0, roll + 0.0, pitch + 0.0, yaw + 0.0};
}

/// Rounding noise (1e-16) printed as "-0.000000" or "1.6e-16" reads like a real value.
std::vector<double> tidy(std::vector<double> v, double eps) {
  for (double& x : v) x = std::abs(x) < eps ? 0.0 : x;
  return v;
}

std::string formatPose(const drl::Pose3& p) {
  const auto v = tidy(xyzrpy(p), 5e-7);
  char buf[256];
  std::snprintf(buf, sizeof buf, "x %.6f  y %.6f  z %.6f  roll %.6f  pitch %.6f  yaw %.6f (m, rad)",
                v[0], v[1], v[2], v[3], v[4], v[5]);
  return buf;
}

/// Value for --gt-correction reproducing an alignment: A = T_corr^-1, so T_corr = A^-1.
std::string correctionArgument(const drl::Pose3& alignment_times_correction_inv, bool planar) {
  const auto v = tidy(xyzrpy(alignment_times_correction_inv.inverse()), 1e-12);
  char buf[256];
  if (planar) {
    std::snprintf(buf, sizeof buf, "\"%.9g %.9g %.9g\"", v[0], v[1], v[5]);
  } else {
    std::snprintf(buf, sizeof buf, "\"%.9g %.9g %.9g %.9g %.9g %.9g\"", v[0], v[1], v[2], v[3],
                  v[4], v[5]);
  }
  return buf;
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string jsonPose(const drl::Pose3& p) {
  const auto v = xyzrpy(p);
  return "{\"x\": " + jsonNumber(v[0]) + ", \"y\": " + jsonNumber(v[1]) +
         ", \"z\": " + jsonNumber(v[2]) + ", \"roll\": " + jsonNumber(v[3]) +
         ", \"pitch\": " + jsonNumber(v[4]) + ", \"yaw\": " + jsonNumber(v[5]) + "}";
}

std::string jsonStats(const drl::eval::ErrorStatistics& s, double unit) {
  return "{\"count\": " + std::to_string(s.count) + ", \"mean\": " + jsonNumber(s.mean * unit) +
         ", \"std\": " + jsonNumber(s.std_dev * unit) +
         ", \"median\": " + jsonNumber(s.median * unit) + ", \"p95\": " + jsonNumber(s.p95 * unit) +
         ", \"max\": " + jsonNumber(s.max * unit) + ", \"rmse\": " + jsonNumber(s.rmse * unit) +
         "}";
}

void writeJson(const std::string& path, const Arguments& a, const drl::eval::EvaluationResult& r,
               const std::optional<Consistency>& consistency) {
  std::ofstream f(path);
  if (!f) throw drl::Error("cannot write JSON file '" + path + "'");
  const bool planar = a.options.mode == drl::eval::ErrorMode::Planar3Dof;
  f << "{\n"
    << "  \"estimate_file\": " << jsonString(a.estimate_file) << ",\n"
    << "  \"ground_truth_file\": " << jsonString(a.ground_truth_file) << ",\n"
    << "  \"mode\": \"" << (planar ? "3dof" : "6dof") << "\",\n"
    << "  \"estimates\": " << r.estimates << ",\n"
    << "  \"scored\": " << r.scored << ",\n"
    << "  \"not_scored\": " << r.notScored() << ",\n"
    << "  \"not_scored_outside_gt_span\": " << r.outside_span << ",\n"
    << "  \"not_scored_gt_gap\": " << r.gap_too_large << ",\n"
    << "  \"sensor_updates\": "
    << (r.sensor_updates ? std::to_string(*r.sensor_updates) : std::string("null")) << ",\n"
    << "  \"coverage\": " << (r.coverage ? jsonNumber(*r.coverage) : std::string("null")) << ",\n"
    << "  \"gt_correction\": " << jsonPose(a.options.gt_correction) << ",\n"
    << "  \"gt_time_offset_s\": " << jsonNumber(r.time_offset) << ",\n"
    << "  \"time_offset_searched\": " << (a.options.search_time_offset > 0 ? "true" : "false")
    << ",\n"
    << "  \"max_gt_gap_s\": " << jsonNumber(a.options.max_gt_gap) << ",\n"
    << "  \"aligned\": " << (a.options.align ? "true" : "false") << ",\n"
    << "  \"alignment\": " << jsonPose(r.alignment) << ",\n"
    << "  \"translation_error_mm\": " << jsonStats(r.translation, 1000.0) << ",\n"
    << "  \"rotation_error_deg\": " << jsonStats(r.rotation, 180.0 / std::numbers::pi) << ",\n";
  if (consistency) {
    const drl::eval::NeesSummary& n = consistency->nees;
    f << "  \"nees\": {\"count\": " << n.count << ", \"mean\": " << jsonNumber(n.mean())
      << ", \"lower_bound_95\": " << jsonNumber(n.lowerBound())
      << ", \"upper_bound_95\": " << jsonNumber(n.upperBound())
      << ", \"dimension\": " << n.dimension
      << ", \"overconfidence\": " << jsonNumber(n.overconfidence())
      << ", \"without_covariance\": " << consistency->without_covariance << "},\n";
  }
  f << "  \"std_definition\": \"sample standard deviation (divides by n - 1)\",\n"
    << "  \"p95_definition\": \"linear interpolation between closest ranks\"\n"
    << "}\n";
  f.close();  // the buffered rest is written here: a full disk shows only now
  if (!f) throw drl::Error("error writing JSON file '" + path + "'");
}

void printStatsRow(const char* name, const drl::eval::ErrorStatistics& s, double unit,
                   int decimals) {
  std::printf("  %-18s", name);
  for (double v : {s.mean, s.std_dev, s.median, s.p95, s.max, s.rmse}) {
    std::printf(" %10.*f", decimals, v * unit);
  }
  std::printf("\n");
}

void printSummary(const Arguments& a, const drl::eval::EvaluationResult& r) {
  const bool planar = a.options.mode == drl::eval::ErrorMode::Planar3Dof;
  std::printf("estimate:      %s\n", a.estimate_file.c_str());
  std::printf("ground truth:  %s\n", a.ground_truth_file.c_str());
  std::printf("mode:          %s\n", planar ? "3dof (xy distance, |shortest yaw difference|)"
                                            : "6dof (3D distance, angle of R_gt^T R_est)");
  std::printf("gt correction: pose_in_map = T_corr^-1 * pose_gt, T_corr = %s\n",
              formatPose(a.options.gt_correction).c_str());
  std::printf("time offset:   estimate at t vs ground truth at t + (%.6f) s%s\n", r.time_offset,
              a.options.search_time_offset > 0 ? " (searched)" : "");
  if (a.options.align) {
    std::printf("alignment:     pose = A * T_corr^-1 * pose_gt, A = %s\n",
                formatPose(r.alignment).c_str());
    std::printf("               (equivalent to --gt-correction %s%s)\n",
                correctionArgument(r.alignment * a.options.gt_correction.inverse(), planar).c_str(),
                a.options.search_time_offset > 0 ? " with --gt-time-offset as above" : "");
  }
  std::printf("estimates:     %zu\n", r.estimates);
  std::printf("scored:        %zu\n", r.scored);
  std::printf(
      "not scored:    %zu (%zu outside the ground-truth time span, %zu in ground-truth "
      "gaps > %g s)\n",
      r.notScored(), r.outside_span, r.gap_too_large, a.options.max_gt_gap);
  if (r.coverage) {
    std::printf("coverage:      %.2f %% (%zu estimates / %zu sensor updates; scored %zu)\n",
                100.0 * *r.coverage, r.estimates, *r.sensor_updates, r.scored);
  }
  std::printf("\n  %-18s %10s %10s %10s %10s %10s %10s\n", "error", "mean", "std", "median", "p95",
              "max", "rmse");
  printStatsRow("translation (mm)", r.translation, 1000.0, 3);
  printStatsRow("rotation (deg)", r.rotation, 180.0 / std::numbers::pi, 4);
  std::printf(
      "  (over %zu scored estimates; std = sample standard deviation, n - 1; p95 = linear "
      "interpolation between closest ranks)\n",
      r.scored);
}

/// scripts/plot_evaluation.py: installed next to drl_evaluate, else in the source tree.
std::string plotScript() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto beside = exe.parent_path() / "plot_evaluation.py";
    if (std::filesystem::is_regular_file(beside, ec)) return beside.string();
  }
  return DRL_PLOT_SCRIPT;
}

void writePlot(const Arguments& a, const drl::Trajectory& estimate,
               const drl::Trajectory& ground_truth, const drl::eval::EvaluationResult& r) {
  std::optional<drl::OccupancyGrid> map;
  if (!a.map_file.empty()) map = drl::loadOccupancyGrid(a.map_file);
  drl::eval::PlotOptions po;
  po.script = plotScript();
  po.map = map ? &*map : nullptr;
  po.title = a.title.empty() ? std::filesystem::path(a.estimate_file).filename().string() + " vs " +
                                   std::filesystem::path(a.ground_truth_file).filename().string()
                             : a.title;
  drl::eval::writeEvaluationPlot(a.plot_file, r, estimate,
                                 drl::eval::groundTruthInEstimateFrame(ground_truth, a.options, r),
                                 po);
}

}  // namespace

static int run(int argc, char** argv) {
  Arguments a;
  CLI::App app(kDescription, "drl_evaluate");
  defineOptions(app, a);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << "drl_evaluate: " << e.what() << "\n\n" << app.help();
    return kExitBadInput;
  }
  try {
    if (!a.map_file.empty() && a.plot_file.empty()) {
      std::cerr << "drl_evaluate: note: --map is only used with --plot\n";
    }
    const drl::Trajectory estimate = readTrajectory(a.estimate_file, "estimate");
    const drl::Trajectory ground_truth = readTrajectory(a.ground_truth_file, "ground-truth");
    drl::eval::EvaluationResult r;
    try {
      r = drl::eval::evaluate(estimate, ground_truth, a.options);
    } catch (const drl::Error& e) {
      throw drl::Error("cannot evaluate '" + a.estimate_file + "' against '" + a.ground_truth_file +
                       "': " + e.what());
    }
    printSummary(a, r);
    std::optional<Consistency> consistency;
    if (!a.covariance_file.empty()) {
      if (a.options.align)
        throw drl::Error(
            "--covariances needs the ground truth in the map frame the covariances are in: "
            "not with --align (give --gt-correction instead)");
      consistency = checkConsistency(a, r);
      printConsistency(*consistency);
    }
    if (!a.json_file.empty()) writeJson(a.json_file, a, r, consistency);
    if (!a.csv_file.empty()) drl::eval::writeErrorsCsv(a.csv_file, r);
    if (!a.plot_file.empty()) writePlot(a, estimate, ground_truth, r);
    return 0;
  } catch (const drl::Error& e) {
    std::cerr << "drl_evaluate: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "drl_evaluate: internal error: " << e.what() << "\n";
    return 1;
  }
}

// The summary on standard output is part of the result: a failed write (a full disk, a closed
// pipe) is an error, never exit 0 with the output lost.
int main(int argc, char** argv) { return drl::cli::finishStdout("drl_evaluate", run(argc, argv)); }
