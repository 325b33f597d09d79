#pragma once
// The evaluation figure: the estimated and ground-truth paths in the xy plane (optionally over
// the occupancy grid, cropped around them), and the translation and rotation errors over time,
// in the spirit of the DRL paper's result figures (estimate blue, ground truth green).

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "drl/eval/plot.hpp"
#include "drl/eval/trajectory_evaluation.hpp"
#include "drl/core/occupancy_grid.hpp"

namespace drl::eval {

struct PlotOptions {
  std::string title;
  std::string subtitle;
  const OccupancyGrid* map = nullptr;  ///< drawn under the paths when set
  int width = 1200;
};

namespace detail {

inline Rgb mapCellColor(std::int8_t v) {
  if (v == OccupancyGrid::kUnknown) return {214, 214, 214};
  // 0 (free) -> white, 100 (occupied) -> dark grey, scale-mode values in between.
  const double occ = std::clamp(v / 100.0, 0.0, 1.0);
  const auto g = static_cast<std::uint8_t>(std::lround(255.0 - occ * (255.0 - 40.0)));
  return {g, g, g};
}

/// Consecutive samples further apart in time than 5x the median spacing are not joined: a line
/// across unscored stretches would suggest errors that were never measured.
inline std::vector<double> breakAtGaps(const std::vector<double>& t, std::vector<double>& y) {
  std::vector<double> dts;
  for (std::size_t i = 1; i < t.size(); ++i) dts.push_back(t[i] - t[i - 1]);
  if (dts.empty()) return t;
  std::nth_element(dts.begin(), dts.begin() + static_cast<std::ptrdiff_t>(dts.size() / 2),
                   dts.end());
  const double limit = 5.0 * std::max(dts[dts.size() / 2], 1e-6);
  std::vector<double> tx;
  std::vector<double> yy;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (i > 0 && t[i] - t[i - 1] > limit) {
      tx.push_back(std::numeric_limits<double>::quiet_NaN());
      yy.push_back(std::numeric_limits<double>::quiet_NaN());
    }
    tx.push_back(t[i]);
    yy.push_back(y[i]);
  }
  y = std::move(yy);
  return tx;
}

/// One error-over-time strip with its mean as a dashed orange line.
inline void errorStrip(Canvas& canvas, int x0, int y0, int x1, int y1, double t0, double t1,
                       const std::vector<double>& t, std::vector<double> values, Rgb colour,
                       const std::string& ylabel, const std::string& unit, double mean,
                       bool time_label) {
  double vmax = 0.0;
  for (double v : values) vmax = std::max(vmax, v);
  if (!(vmax > 0.0)) vmax = 1.0;
  Axes ax(canvas, x0, y0, x1, y1, t0, t1, 0.0, 1.08 * vmax);
  ax.grid();
  const std::vector<double> tx = breakAtGaps(t, values);
  ax.plot(tx, values, colour, 2.0);
  if (t.size() <= 1500) ax.points(tx, values, colour, 1.8);
  if (std::isfinite(mean)) {
    ax.clipToBox();
    const double y = ax.py(mean);
    for (double x = x0; x < x1; x += 16)
      canvas.line(x, y, std::min(x + 9.0, double(x1)), y, colors::kOrange, 2.0);
    canvas.resetClip();
  }
  ax.frame(time_label ? "time since the first estimate (s)" : "", ylabel);
  if (std::isfinite(mean)) {
    // No space before the degree sign, as usual for angles.
    const std::string sep = unit == "\u00b0" ? "" : " ";
    ax.legend({{"mean " + formatSignificant(mean) + sep + unit, colors::kOrange}});
  }
}

}  // namespace detail

/// Renders the figure. gt_in_frame is the ground truth as compared (see
/// groundTruthInEstimateFrame); only its part within the estimate's time span is drawn.
inline Canvas renderEvaluationPlot(const EvaluationResult& result, const Trajectory& estimate,
                                   const Trajectory& gt_in_frame, const PlotOptions& options) {
  if (estimate.empty()) throw Error("plot: the estimated trajectory is empty");
  const int width = std::max(600, options.width);
  const int left = 130;
  const int right = width - 40;
  const int scale = 2;

  double t0 = estimate.front().stamp;
  double t1 = estimate.front().stamp;
  for (const auto& p : estimate) {
    t0 = std::min(t0, p.stamp);
    t1 = std::max(t1, p.stamp);
  }

  std::vector<double> ex, ey, gx, gy;
  for (const auto& p : estimate) {
    ex.push_back(p.pose.translation().x());
    ey.push_back(p.pose.translation().y());
  }
  for (const auto& p : gt_in_frame) {
    if (p.stamp < t0 - 1e-6 || p.stamp > t1 + 1e-6) continue;
    gx.push_back(p.pose.translation().x());
    gy.push_back(p.pose.translation().y());
  }
  double xmin = *std::min_element(ex.begin(), ex.end());
  double xmax = *std::max_element(ex.begin(), ex.end());
  double ymin = *std::min_element(ey.begin(), ey.end());
  double ymax = *std::max_element(ey.begin(), ey.end());
  for (std::size_t i = 0; i < gx.size(); ++i) {
    xmin = std::min(xmin, gx[i]);
    xmax = std::max(xmax, gx[i]);
    ymin = std::min(ymin, gy[i]);
    ymax = std::max(ymax, gy[i]);
  }
  // Crop margin: 10% of the extent plus half a metre; over a map, 30% plus 2 m, so the walls the
  // laser was matched against are in view (rooms are usually larger than the driven path).
  const double extent = std::max(xmax - xmin, ymax - ymin);
  const double margin = options.map != nullptr ? 0.3 * extent + 2.0 : 0.1 * extent + 0.5;
  xmin -= margin;
  xmax += margin;
  ymin -= margin;
  ymax += margin;

  const int title_h = options.subtitle.empty() ? 50 : 80;
  const int box_w = right - left;
  const int box_h =
      std::clamp(static_cast<int>(std::lround(box_w * (ymax - ymin) / (xmax - xmin))), 320, 900);
  const int top0 = title_h;
  const int top1 = top0 + box_h;
  const int strip_h = 210;
  const int s1a = top1 + 90;
  const int s1b = s1a + strip_h;
  const int s2a = s1b + 50;
  const int s2b = s2a + strip_h;
  const int height = s2b + 80;

  Canvas canvas(width, height);
  if (!options.title.empty()) {
    canvas.text(width / 2.0, 14, options.title, colors::kBlack, scale, Anchor::Middle);
  }
  if (!options.subtitle.empty()) {
    canvas.text(width / 2.0, 44, options.subtitle, colors::kAxis, scale, Anchor::Middle);
  }

  // --- top: paths in the xy plane -----------------------------------------------------------
  Axes path(canvas, left, top0, right, top1, xmin, xmax, ymin, ymax);
  path.equalAspect();
  if (options.map != nullptr) {
    // Inverse mapping: each plot pixel samples the cells under it, so any crop, zoom and map
    // origin yaw are handled alike. When a pixel spans several cells it is sampled on a k x k
    // sub-grid and the most occupied sample wins: walls one cell thick would otherwise alias
    // away when the map is shown at less than one pixel per cell.
    const double pixel = (path.xmax() - path.xmin()) / (right - left);
    const int k = std::clamp(static_cast<int>(std::ceil(pixel / options.map->resolution)), 1, 8);
    for (int row = top0; row < top1; ++row) {
      for (int col = left; col < right; ++col) {
        std::int8_t best = OccupancyGrid::kUnknown;
        for (int sy = 0; sy < k; ++sy) {
          for (int sx = 0; sx < k; ++sx) {
            const Eigen::Vector2d p(path.dataX(col) + ((sx + 0.5) / k - 0.5) * pixel,
                                    path.dataY(row) + ((sy + 0.5) / k - 0.5) * pixel);
            best = std::max(best, options.map->valueAt(p));
          }
        }
        canvas.blend(col, row, detail::mapCellColor(best));
      }
    }
  }
  path.grid(options.map != nullptr ? Rgb{190, 200, 230} : colors::kGrid);
  // Ground truth wider and underneath, so it stays visible as a halo where the two coincide.
  path.plot(gx, gy, colors::kGreen, 4.5);
  path.plot(ex, ey, colors::kBlue, 1.8);
  if (ex.size() <= 3000) path.points(ex, ey, colors::kBlue, 2.0);
  path.clipToBox();
  canvas.circle(path.px(ex.front()), path.py(ey.front()), 7.0, colors::kRed, 2.5);
  canvas.resetClip();
  path.frame("x (m)", "y (m)", scale);
  path.legend({{"estimate (" + std::to_string(estimate.size()) + " poses)", colors::kBlue},
               {"ground truth", colors::kGreen},
               {"start", colors::kRed}},
              scale);

  // --- bottom: errors over time ---------------------------------------------------------------
  std::vector<double> t, te, re;
  for (const PoseError& e : result.errors) {
    t.push_back(e.stamp - t0);
    te.push_back(e.translation * 1000.0);
    re.push_back(degrees(e.rotation));
  }
  const double span = std::max(t1 - t0, 1e-3);
  detail::errorStrip(canvas, left, s1a, right, s1b, 0.0, span, t, te, colors::kBlue,
                     "translation (mm)", "mm", result.translation.mean * 1000.0, false);
  detail::errorStrip(canvas, left, s2a, right, s2b, 0.0, span, t, re, colors::kRed,
                     "rotation (\u00b0)", "\u00b0", degrees(result.rotation.mean), true);
  return canvas;
}

inline void writeEvaluationPlot(const std::string& path, const EvaluationResult& result,
                                const Trajectory& estimate, const Trajectory& gt_in_frame,
                                const PlotOptions& options) {
  renderEvaluationPlot(result, estimate, gt_in_frame, options).writePng(path);
}

}  // namespace drl::eval
