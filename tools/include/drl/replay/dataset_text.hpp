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
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"

namespace drl::dataset_detail {

inline bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

/// One text file of a dataset, handed out line by line with line numbers so every error can
/// name the file and the line. Read in chunks through a buffer of a few hundred kilobytes, not
/// whole: holding a recording's 6 MB scan file as text doubled the reader's memory, and
/// allocating it cost a fifth of drl_localize's start-up on the Jarvis dataset (issue 12).
/// A line handed out stays valid until the next call.
class TextFile {
 public:
  /// Only regular files: a device or a pipe could be read without end.
  explicit TextFile(std::filesystem::path path) : path_(std::move(path)) {
    std::error_code ec;
    const auto status = std::filesystem::status(path_, ec);
    if (ec || !std::filesystem::exists(status))
      throw Error("dataset '" + path_.string() + "': cannot open file");
    if (!std::filesystem::is_regular_file(status))
      throw Error("dataset '" + path_.string() + "': not a regular file");
    in_.open(path_, std::ios::binary);
    if (!in_) throw Error("dataset '" + path_.string() + "': cannot open file");
    buffer_.resize(kChunk);
  }

  const std::filesystem::path& path() const { return path_; }

  /// Next line without its end of line (and without a trailing '\r'); false at end of file.
  bool nextLine(std::string_view& line) {
    std::size_t stop = findNewline();
    while (stop == std::string::npos && !eof_) {
      refill();
      stop = findNewline();
    }
    if (stop == std::string::npos) {  // the last line has no end of line
      if (pos_ >= end_) return false;
      stop = end_;
    }
    line = std::string_view(buffer_.data() + pos_, stop - pos_);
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
  static constexpr std::size_t kChunk = std::size_t{256} << 10;

  std::size_t findNewline() const {
    const void* hit = pos_ < end_ ? std::memchr(buffer_.data() + pos_, '\n', end_ - pos_) : nullptr;
    return hit ? static_cast<std::size_t>(static_cast<const char*>(hit) - buffer_.data())
               : std::string::npos;
  }
  /// Moves the unread tail to the front and reads the next chunk behind it (the buffer grows
  /// only for a line longer than it).
  void refill() {
    const std::size_t tail = end_ - pos_;
    std::memmove(buffer_.data(), buffer_.data() + pos_, tail);
    pos_ = 0;
    end_ = tail;
    if (buffer_.size() - end_ < kChunk / 2) buffer_.resize(buffer_.size() * 2);
    in_.read(buffer_.data() + end_, static_cast<std::streamsize>(buffer_.size() - end_));
    end_ += static_cast<std::size_t>(in_.gcount());
    if (in_.bad()) throw Error("dataset '" + path_.string() + "': read error");
    if (in_.eof()) eof_ = true;
  }

  std::filesystem::path path_;
  std::ifstream in_;
  std::vector<char> buffer_;
  std::size_t pos_ = 0, end_ = 0;
  bool eof_ = false;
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
