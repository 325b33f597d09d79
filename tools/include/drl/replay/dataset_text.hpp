#pragma once
// The text files of a drl dataset, read whole and split into whitespace-separated tokens by
// hand; numbers are parsed with std::from_chars. A dataset holds millions of numbers and
// iostream extraction is several times slower; from_chars is also locale-independent (a program
// that set a German LC_NUMERIC must still read "0.5"), accepts "nan" / "inf" / "-inf", and
// rounds correctly, so floats written with %.9g and doubles written with %.17g read back
// bit-identical. Every error names the file and the line.

#include <charconv>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"

namespace drl::dataset_detail {

inline bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

/// One text file of a dataset, read whole, handed out line by line with line numbers so every
/// error can name the file and the line.
class TextFile {
 public:
  explicit TextFile(std::filesystem::path path) : path_(std::move(path)) {
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw Error("dataset '" + path_.string() + "': cannot open file");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw Error("dataset '" + path_.string() + "': read error");
    text_ = std::move(ss).str();
  }

  const std::filesystem::path& path() const { return path_; }

  /// Next line without its end of line (and without a trailing '\r'); false at end of file.
  bool nextLine(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string::npos ? text_.size() : end;
    line = std::string_view(text_).substr(pos_, stop - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = stop + 1;
    ++line_no_;
    return true;
  }

  /// Next line that is neither blank nor a '#' comment.
  bool nextDataLine(std::string_view& line) {
    while (nextLine(line)) {
      const auto first = line.find_first_not_of(" \t");
      if (first != std::string_view::npos && line[first] != '#') return true;
    }
    return false;
  }

  /// The tokens of the next data line; false at end of file.
  bool nextRecord(std::vector<std::string_view>& tokens);

  std::size_t lineNo() const { return line_no_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw Error("dataset '" + path_.string() + "' line " + std::to_string(line_no_) + ": " + what);
  }

 private:
  std::filesystem::path path_;
  std::string text_;
  std::size_t pos_ = 0;
  std::size_t line_no_ = 0;
};

inline void tokenize(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isBlank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !isBlank(line[i])) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
}

inline bool TextFile::nextRecord(std::vector<std::string_view>& tokens) {
  std::string_view line;
  if (!nextDataLine(line)) return false;
  tokenize(line, tokens);
  return true;
}

/// Fails unless the record has `n` fields; `layout` describes them ("'a b c'" or "(...)").
inline void expectFields(const TextFile& file, const std::vector<std::string_view>& t,
                         std::size_t n, const std::string& layout) {
  if (t.size() != n) {
    file.fail("expected " + std::to_string(n) + " fields " + layout + ", found " +
              std::to_string(t.size()));
  }
}

/// Parses a whole token as a number (float, double or unsigned integer); "nan", "inf" and
/// "-inf" are accepted for floating-point types.
template <typename T>
T parseNumber(const TextFile& file, std::string_view token, std::string_view field) {
  T value{};
  const char* begin = token.data();
  const char* end = token.data() + token.size();
  // from_chars rejects a leading '+', which other writers may produce.
  if (begin != end && *begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end) {
    file.fail("field '" + std::string(field) + "': cannot parse '" + std::string(token) +
              "' as a number");
  }
  return value;
}

/// A 0 / 1 field.
inline bool parseFlag(const TextFile& file, std::string_view token, std::string_view field) {
  if (token != "0" && token != "1") {
    file.fail("field '" + std::string(field) + "': expected 0 or 1, found '" + std::string(token) +
              "'");
  }
  return token == "1";
}

inline double parseStamp(const TextFile& file, std::string_view token, std::string_view field) {
  const double s = parseNumber<double>(file, token, field);
  if (!std::isfinite(s))
    file.fail("non-finite " + std::string(field) + " '" + std::string(token) + "'");
  return s;
}

/// x y z qx qy qz qw from field `first` on.
inline Pose3 parsePose(const TextFile& file, const std::vector<std::string_view>& t,
                       std::size_t first) {
  double v[7];
  static constexpr std::string_view names[7] = {"x", "y", "z", "qx", "qy", "qz", "qw"};
  for (int k = 0; k < 7; ++k) {
    v[k] = parseNumber<double>(file, t[first + k], names[k]);
    if (!std::isfinite(v[k]))
      file.fail("non-finite pose value '" + std::string(t[first + k]) + "'");
  }
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (q.norm() < 1e-6) file.fail("zero quaternion");
  return makePose3(Eigen::Vector3d(v[0], v[1], v[2]), q);
}

/// Checks the number of records of a file against its manifest entry.
inline void checkCount(const std::filesystem::path& path, std::size_t expected, std::size_t found,
                       const char* what) {
  if (expected != found) {
    throw Error("dataset '" + path.string() + "': expected " + std::to_string(expected) + " " +
                what + " (as the manifest says), found " + std::to_string(found));
  }
}

}  // namespace drl::dataset_detail
