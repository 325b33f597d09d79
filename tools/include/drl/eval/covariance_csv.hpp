#pragma once
// Reads the pose covariances back from drl_localize's / drl_localize_3d's diagnostics CSV
// (--diagnostics): the `stamp` column and the `cov_<axis>_<axis>` columns (the upper triangle
// over x, y, yaw or over x, y, z, roll, pitch, yaw), for drl_evaluate --covariances.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "drl/core/error.hpp"

namespace drl::eval {

struct StampedCovariance {
  double stamp = 0.0;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

namespace covariance_csv_detail {

inline int axisIndex(const std::string& name) {
  static const char* const kAxes[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  for (int i = 0; i < 6; ++i)
    if (name == kAxes[i]) return i;
  return -1;
}

inline std::vector<std::string> splitCommas(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace covariance_csv_detail

/// Every row's stamp and covariance, in file order. Errors name the file and the line.
inline std::vector<StampedCovariance> readCovarianceCsv(const std::string& path) {
  using namespace covariance_csv_detail;
  std::ifstream in(path);
  if (!in) throw Error("cannot read diagnostics file '" + path + "'");
  std::string line;
  if (!std::getline(in, line)) throw Error("diagnostics file '" + path + "' is empty");
  const std::vector<std::string> header = splitCommas(line);
  struct Column {
    std::size_t index;
    int row, col;
  };
  std::vector<Column> columns;
  std::size_t stamp_column = header.size();
  for (std::size_t k = 0; k < header.size(); ++k) {
    const std::string& h = header[k];
    if (h == "stamp") stamp_column = k;
    if (h.rfind("cov_", 0) != 0) continue;
    const std::size_t split = h.find('_', 4);
    const int a = split == std::string::npos ? -1 : axisIndex(h.substr(4, split - 4));
    const int b = split == std::string::npos ? -1 : axisIndex(h.substr(split + 1));
    if (a < 0 || b < 0)
      throw Error("diagnostics file '" + path + "': unknown covariance column '" + h + "'");
    columns.push_back({k, a, b});
  }
  if (stamp_column == header.size() || columns.empty())
    throw Error("diagnostics file '" + path +
                "' has no stamp or no cov_* columns (written by drl_localize --diagnostics?)");
  std::vector<StampedCovariance> out;
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string> fields = splitCommas(line);
    if (fields.size() != header.size())
      throw Error("diagnostics file '" + path + "', line " + std::to_string(line_no) + ": " +
                  std::to_string(fields.size()) + " fields, the header has " +
                  std::to_string(header.size()));
    auto number = [&](std::size_t k) {
      std::size_t used = 0;
      double v = NAN;
      try {
        v = std::stod(fields[k], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != fields[k].size() || !std::isfinite(v))
        throw Error("diagnostics file '" + path + "', line " + std::to_string(line_no) +
                    ": column '" + header[k] + "' is not a finite number: '" + fields[k] + "'");
      return v;
    };
    StampedCovariance row;
    row.stamp = number(stamp_column);
    for (const Column& c : columns) {
      const double v = number(c.index);
      row.covariance(c.row, c.col) = v;
      row.covariance(c.col, c.row) = v;
    }
    out.push_back(row);
  }
  return out;
}

/// The row whose stamp is within `tolerance` of `stamp` (rows sorted by stamp), or nullptr.
inline const StampedCovariance* covarianceAt(const std::vector<StampedCovariance>& sorted,
                                             double stamp, double tolerance = 1e-6) {
  const auto it =
      std::lower_bound(sorted.begin(), sorted.end(), stamp - tolerance,
                       [](const StampedCovariance& c, double t) { return c.stamp < t; });
  if (it == sorted.end() || it->stamp > stamp + tolerance) return nullptr;
  return &*it;
}

}  // namespace drl::eval
