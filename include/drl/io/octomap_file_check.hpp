#pragma once
// Structural check of an OctoMap file (.bt binary or .ot full tree) before OctoMap reads it.
// OctoMap's readers trust the byte stream: a truncated .ot file loads as a smaller tree
// without an error (measured with liboctomap 1.9.7: 2340 of 2352 bytes read as 442 of 444
// nodes), and a node stream that claims children past the tree's 16 levels makes the
// recursive reader build nodes OctoMap's keys cannot address. This walks the same stream
// with bounds and a depth limit and refuses anything OctoMap would misread, naming the file
// and what is wrong; it needs no OctoMap (the drl::octomap adapter,
// drl/adapters/octomap_map_file.hpp, reads the checked bytes).
//
// The formats, as OctoMap 1.9 writes them: a first line ("# Octomap OcTree binary file" or
// "# Octomap OcTree file"), '#' comment lines, "id <type>", "size <nodes>", "res <m>",
// "data", then the nodes depth first from the root. A .bt node is two bytes holding two bits
// per child (00 unknown, 01 occupied leaf, 10 free leaf, 11 inner node, whose own two bytes
// follow); a .ot node is its 4-byte float log-odds and one byte with a bit per existing child.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "drl/core/error.hpp"

namespace drl {

struct OctoMapFileHeader {
  bool binary = true;           // .bt (free / occupied per leaf) or .ot (log-odds per node)
  std::string id;               // the tree type, "OcTree" for the files drl reads
  std::size_t nodes = 0;        // the header's node count, checked against the data
  double resolution = 0.0;      // edge of a finest voxel (m)
  std::size_t data_offset = 0;  // first byte of the node stream
};

namespace detail {

/// The finest level of an OctoMap tree (16-bit keys): nodes there have no children.
constexpr int kOctoMapDepth = 16;

[[noreturn]] inline void octoMapFileError(const std::string& name, const std::string& what) {
  throw Error("OctoMap file '" + name + "': " + what);
}

// The node stream from `offset`, counted and bounds-checked.
class OctoMapStreamCheck {
 public:
  OctoMapStreamCheck(std::string_view bytes, std::size_t offset, const std::string& name)
      : bytes_(bytes), at_(offset), name_(name) {}

  std::size_t nodes() const { return nodes_; }
  std::size_t end() const { return at_; }

  // A .bt inner node at `depth` (its children are at depth + 1, 16 at the deepest): two
  // bytes of child codes, then the children that are inner nodes themselves, in order.
  void binaryNode(int depth) {
    if (depth >= kOctoMapDepth) deeper(depth + 1);
    const std::uint8_t* b = take(2, depth);
    ++nodes_;
    for (int child = 0; child < 8; ++child) {
      const unsigned code = (b[child / 4] >> (2 * (child % 4))) & 3u;
      if (code == 3u)
        binaryNode(depth + 1);
      else if (code != 0u)
        ++nodes_;  // a free or occupied leaf
    }
  }

  // A .ot node at `depth` (4-byte log-odds, one byte of child bits) and its children.
  void fullNode(int depth) {
    const std::uint8_t* b = take(5, depth);
    float log_odds;
    std::memcpy(&log_odds, b, sizeof log_odds);
    if (!std::isfinite(log_odds))
      fail("a node at depth " + std::to_string(depth) + " has a non-finite log-odds value");
    ++nodes_;
    const std::uint8_t children = b[4];
    if (children != 0 && depth >= kOctoMapDepth) deeper(depth + 1);
    for (int child = 0; child < 8; ++child)
      if (children & (1u << child)) fullNode(depth + 1);
  }

  [[noreturn]] void fail(const std::string& what) const { octoMapFileError(name_, what); }

 private:
  const std::uint8_t* take(std::size_t n, int depth) {
    if (bytes_.size() - at_ < n)
      fail("truncated: the node stream ends inside a node at depth " + std::to_string(depth) +
           " (byte " + std::to_string(at_) + " of " + std::to_string(bytes_.size()) + ")");
    const auto* p = reinterpret_cast<const std::uint8_t*>(bytes_.data() + at_);
    at_ += n;
    return p;
  }
  [[noreturn]] void deeper(int depth) const {
    fail("a node at depth " + std::to_string(depth) + " (byte " + std::to_string(at_) +
         "): the tree is deeper than OctoMap's " + std::to_string(kOctoMapDepth) + " levels");
  }

  std::string_view bytes_;
  std::size_t at_;
  std::string name_;
  std::size_t nodes_ = 0;
};

// The next '\n'-terminated line from `at` (without the '\n'); false at the end of the bytes.
inline bool nextHeaderLine(std::string_view bytes, std::size_t& at, std::string_view& line) {
  if (at >= bytes.size()) return false;
  const std::size_t end = bytes.find('\n', at);
  if (end == std::string_view::npos) return false;  // a header line always ends in '\n'
  line = bytes.substr(at, end - at);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  at = end + 1;
  return true;
}

}  // namespace detail

/// Checks the bytes of an OctoMap file named `name` (for messages) and returns its header;
/// throws drl::Error naming the file and the line or byte of the first problem: a wrong
/// first line, a missing or invalid id / size / res, an unknown header keyword, a node
/// stream that is truncated, deeper than 16 levels, holds a non-finite log-odds (.ot),
/// holds another number of nodes than the header says, or is followed by stray bytes.
inline OctoMapFileHeader checkOctoMapFile(std::string_view bytes, const std::string& name) {
  OctoMapFileHeader h;
  const auto fail = [&](const std::string& what) { detail::octoMapFileError(name, what); };
  std::size_t at = 0;
  std::string_view line;
  if (!detail::nextHeaderLine(bytes, at, line))
    fail("empty, or not an OctoMap file (no header line)");
  if (line.rfind("# Octomap OcTree binary file", 0) == 0) {
    h.binary = true;
  } else if (line.rfind("# Octomap OcTree file", 0) == 0) {
    h.binary = false;
  } else {
    fail(
        "line 1: not an OctoMap file (expected '# Octomap OcTree binary file' or "
        "'# Octomap OcTree file')");
  }
  bool have_size = false, have_res = false, have_data = false;
  for (int number = 2; !have_data; ++number) {
    if (!detail::nextHeaderLine(bytes, at, line))
      fail("truncated header: no 'data' line after line " + std::to_string(number - 1));
    const std::string where = "line " + std::to_string(number) + ": ";
    if (line.empty() || line.front() == '#') continue;
    const std::size_t space = line.find(' ');
    const std::string_view key = line.substr(0, space);
    const std::string value(space == std::string_view::npos ? "" : line.substr(space + 1));
    if (key == "data") {
      have_data = true;
    } else if (key == "id") {
      h.id = value == "1" ? "OcTree" : value;  // OctoMap's legacy id of OcTree
    } else if (key == "size") {
      std::size_t used = 0;
      unsigned long long n = 0;
      try {
        n = std::stoull(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != value.size() || value.front() == '-')
        fail(where + "size '" + value + "' is not a node count");
      h.nodes = static_cast<std::size_t>(n);
      have_size = true;
    } else if (key == "res") {
      std::size_t used = 0;
      try {
        h.resolution = std::stod(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != value.size() || !std::isfinite(h.resolution) ||
          !(h.resolution > 0.0))
        fail(where + "res '" + value + "' is not a positive resolution in metres");
      have_res = true;
    } else {
      fail(where + "unknown header keyword '" + std::string(key) + "'");
    }
  }
  if (h.id.empty()) fail("the header has no 'id' line");
  if (h.id != "OcTree")
    fail("holds an octomap::" + h.id + "; drl reads OcTree files (occupancy only)");
  if (!have_size) fail("the header has no 'size' line");
  if (!have_res) fail("the header has no 'res' line");
  h.data_offset = at;

  detail::OctoMapStreamCheck stream(bytes, at, name);
  // OctoMap writes no node stream for an empty tree.
  if (h.nodes > 0) {
    if (h.binary)
      stream.binaryNode(0);
    else
      stream.fullNode(0);
  }
  if (stream.nodes() != h.nodes)
    fail("the header says " + std::to_string(h.nodes) + " nodes, the data holds " +
         std::to_string(stream.nodes()));
  if (stream.end() != bytes.size())
    fail(std::to_string(bytes.size() - stream.end()) + " stray bytes after the tree's data (byte " +
         std::to_string(stream.end()) + ")");
  return h;
}

}  // namespace drl
