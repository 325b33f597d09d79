#pragma once
// Checks of PCD and PLY map files before PCL reads them (drl/adapters/pcl_io.hpp). PCL's
// readers trust their headers: a PCD COUNT of 2^62 wraps the size of a point to a few bytes
// and crashes the binary reader, and a PLY "element vertex" count of 4 000 000 000 in a
// 100-byte file makes the reader allocate 48 GB (both reproduced in tests/fuzz's harness;
// docs/reliability.md lists what the fuzzers found). Every count here
// is bounded, multiplied without overflow and compared with the bytes (binary) or lines
// (ascii) the file really holds; a failure names the file and the header line. No PCL needed.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "drl/core/error.hpp"

namespace drl {

namespace point_cloud_file_detail {

/// The largest PCD point (the sum of SIZE x COUNT over the fields) drl accepts.
inline constexpr std::size_t kMaxPcdPointBytes = std::size_t{1} << 16;

inline std::size_t checkedProduct(std::size_t a, std::size_t b, const std::string& path,
                                  const char* what) {
  if (a != 0 && b > std::numeric_limits<std::size_t>::max() / a) {
    throw Error("point cloud file '" + path + "': " + what + " overflows");
  }
  return a * b;
}

/// Bytes of a PLY scalar type, 0 for a name PLY does not define.
inline std::size_t plyTypeBytes(const std::string& type) {
  static const std::map<std::string, std::size_t> bytes{
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  const auto it = bytes.find(type);
  return it == bytes.end() ? 0 : it->second;
}

}  // namespace point_cloud_file_detail

/// Checks a PCD file's header against its data; throws drl::Error naming the file.
inline void checkPcdFile(const std::string& path) {
  namespace d = point_cloud_file_detail;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open point cloud file '" + path + "'");
  std::map<std::string, std::vector<std::string>> header;
  std::string line;
  std::string data_kind;
  std::size_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    // A PCD header is printable ASCII. PCL splits its lines on spaces, tabs and carriage
    // returns only: a 0x10 byte in VIEWPOINT (with a 2-byte float field, refused below) sent
    // its reader into an allocation larger than memory, and bytes >= 0x80 in FIELDS (with a
    // COUNT of 0) into a use after free (both found by scripts/fuzz.sh).
    for (const char c : line) {
      const auto b = static_cast<unsigned char>(c);
      if ((b < 0x20 && b != '\t') || b >= 0x7f) {
        throw Error("point cloud file '" + path + "' line " + std::to_string(line_number) +
                    ": byte " + std::to_string(b) + " in the PCD header (printable ASCII only)");
      }
    }
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    static const std::set<std::string> known{"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                             "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (!known.count(key)) {
      throw Error("point cloud file '" + path +
                  "' is not a valid PCD file (unexpected header line '" + line.substr(0, 40) +
                  "')");
    }
    std::vector<std::string> values;
    for (std::string v; ss >> v;) values.push_back(v);
    if (!header.emplace(key, values).second) {
      throw Error("point cloud file '" + path + "' line " + std::to_string(line_number) +
                  ": a second " + key + " line");
    }
    if (key == "DATA") {
      data_kind = values.empty() ? "" : values[0];
      break;
    }
  }
  for (const char* required : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS", "DATA"}) {
    if (!header.count(required)) {
      throw Error("point cloud file '" + path + "' is not a valid PCD file (header has no " +
                  required + " line)");
    }
  }
  if (header.count("VIEWPOINT")) {
    const std::vector<std::string>& v = header["VIEWPOINT"];
    bool numbers = v.size() == 7;
    for (const std::string& x : v) {
      char* end = nullptr;
      numbers = numbers && std::isfinite(std::strtod(x.c_str(), &end)) && *end == '\0';
    }
    if (!numbers) throw Error("point cloud file '" + path + "': VIEWPOINT needs 7 numbers");
  }
  const std::size_t fields = header["FIELDS"].size();
  if (fields == 0 || header["SIZE"].size() != fields || header["TYPE"].size() != fields ||
      (header.count("COUNT") && header["COUNT"].size() != fields)) {
    throw Error("point cloud file '" + path + "': FIELDS, SIZE, TYPE and COUNT disagree");
  }
  auto toCount = [&](const std::string& s, const char* what) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || s[0] == '-') {
      throw Error("point cloud file '" + path + "': bad " + what + " '" + s + "'");
    }
    return static_cast<std::size_t>(v);
  };
  if (header["POINTS"].size() != 1) throw Error("point cloud file '" + path + "': bad POINTS line");
  const std::size_t points = toCount(header["POINTS"][0], "POINTS");
  // Sizes are products of the header's numbers: each one is bounded before it is multiplied,
  // since PCL computes the same products unchecked (a COUNT of 2^62 wrapped the size of a
  // point to a few bytes, passed, and crashed PCL's binary reader).
  const auto product = [&](std::size_t a, std::size_t b, const char* what) {
    return point_cloud_file_detail::checkedProduct(a, b, path, what);
  };
  std::size_t point_bytes = 0;
  for (std::size_t f = 0; f < fields; ++f) {
    const std::size_t size = toCount(header["SIZE"][f], "SIZE");
    const std::string& type = header["TYPE"][f];
    const bool valid = type == "F" ? (size == 4 || size == 8)
                                   : (type == "I" || type == "U") &&
                                         (size == 1 || size == 2 || size == 4 || size == 8);
    if (!valid) {
      throw Error("point cloud file '" + path + "': TYPE " + type + " with SIZE " +
                  header["SIZE"][f] + " for field '" + header["FIELDS"][f] +
                  "' (F is 4 or 8 bytes, I and U 1, 2, 4 or 8)");
    }
    const std::size_t count = header.count("COUNT") ? toCount(header["COUNT"][f], "COUNT") : 1;
    if (count == 0) {
      throw Error("point cloud file '" + path + "': COUNT 0 for field '" + header["FIELDS"][f] +
                  "'");
    }
    if (std::find(header["FIELDS"].begin(), header["FIELDS"].begin() + static_cast<long>(f),
                  header["FIELDS"][f]) != header["FIELDS"].begin() + static_cast<long>(f)) {
      throw Error("point cloud file '" + path + "': field '" + header["FIELDS"][f] + "' twice");
    }
    // Each term is bounded before the sum (a COUNT of 2^62 - 1 passed the product and wrapped
    // the sum; found by scripts/fuzz.sh). 64 KiB a point is far beyond any PCL point type
    // (a VFH descriptor is 1.2 KiB), and PCL keeps offsets in 32-bit integers.
    const std::size_t field_bytes = product(size, count, "SIZE x COUNT");
    if (field_bytes > d::kMaxPcdPointBytes || point_bytes + field_bytes > d::kMaxPcdPointBytes) {
      throw Error("point cloud file '" + path + "': SIZE x COUNT of field '" + header["FIELDS"][f] +
                  "' makes a point larger than " + std::to_string(d::kMaxPcdPointBytes) + " bytes");
    }
    point_bytes += field_bytes;
  }
  if (header["WIDTH"].size() != 1 || header["HEIGHT"].size() != 1 ||
      product(toCount(header["WIDTH"][0], "WIDTH"), toCount(header["HEIGHT"][0], "HEIGHT"),
              "WIDTH x HEIGHT") != points) {
    throw Error("point cloud file '" + path + "': WIDTH x HEIGHT is not POINTS");
  }
  const std::size_t data_bytes = product(points, point_bytes, "POINTS x point size");
  if (data_kind == "binary") {
    const auto data_start = static_cast<std::size_t>(in.tellg());
    const auto file_size = static_cast<std::size_t>(std::filesystem::file_size(path));
    if (file_size < data_start || file_size - data_start < data_bytes) {
      throw Error("point cloud file '" + path + "' is truncated (binary data shorter than " +
                  std::to_string(points) + " points)");
    }
  } else if (data_kind == "ascii") {
    std::size_t rows = 0;
    while (std::getline(in, line)) rows += line.find_first_not_of(" \t\r") != std::string::npos;
    if (rows < points) {
      throw Error("point cloud file '" + path + "' is truncated (" + std::to_string(rows) + " of " +
                  std::to_string(points) + " points)");
    }
  } else if (data_kind == "binary_compressed") {
    // Two 4-byte sizes (little-endian, as PCL writes them on the x86 and ARM targets) open the
    // data: PCL resized its buffer to the uncompressed size the file claims (1.17 GB from a
    // 300-byte file, found by scripts/fuzz.sh) and decompressed as many bytes as the
    // compressed size claims. Both are checked against the header and the file.
    const auto data_start = static_cast<std::size_t>(in.tellg());
    const auto file_size = static_cast<std::size_t>(std::filesystem::file_size(path));
    unsigned char sizes[8] = {};
    if (file_size < data_start || file_size - data_start < 8 ||
        !in.read(reinterpret_cast<char*>(sizes), 8)) {
      throw Error("point cloud file '" + path + "' is truncated (no compressed data sizes)");
    }
    auto u32 = [&](int at) {
      return static_cast<std::size_t>(sizes[at]) | static_cast<std::size_t>(sizes[at + 1]) << 8 |
             static_cast<std::size_t>(sizes[at + 2]) << 16 |
             static_cast<std::size_t>(sizes[at + 3]) << 24;
    };
    const std::size_t compressed = u32(0), uncompressed = u32(4);
    if (uncompressed != data_bytes) {
      throw Error("point cloud file '" + path + "': compressed data claims " +
                  std::to_string(uncompressed) + " bytes uncompressed, the header " +
                  std::to_string(data_bytes) + " (POINTS x point size)");
    }
    if (compressed > file_size - data_start - 8) {
      throw Error("point cloud file '" + path + "' is truncated (compressed data of " +
                  std::to_string(compressed) + " bytes announced, " +
                  std::to_string(file_size - data_start - 8) + " in the file)");
    }
  } else {
    throw Error("point cloud file '" + path + "': unknown DATA kind '" + data_kind + "'");
  }
}

/// Checks a PLY file's header: the format, each element's count and properties, and that the
/// data can hold the announced elements (binary: at least the bytes of their fixed-size
/// properties, a list counting as its length field; ascii: one line per element). Throws
/// drl::Error naming the file and the header line.
inline void checkPlyFile(const std::string& path) {
  namespace d = point_cloud_file_detail;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open point cloud file '" + path + "'");
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) {
    throw Error("point cloud file '" + path + "' is not a PLY file (no 'ply' magic)");
  }
  std::size_t line_number = 1;
  const auto fail = [&](const std::string& what) {
    throw Error("point cloud file '" + path + "' line " + std::to_string(line_number) + ": " +
                what);
  };
  std::string format;
  std::size_t min_bytes = 0, elements = 0, current_count = 0;
  std::string current_element;
  bool in_element = false, ended = false;
  std::size_t element_min_bytes = 0;  // of the element being read: its fixed-size properties
  const auto finishElement = [&] {
    if (in_element) {
      min_bytes += d::checkedProduct(current_count, element_min_bytes, path, "element size");
      elements += current_count;  // each count < 2^32, one per header line: no overflow
    }
  };
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "comment" || key == "obj_info" || key.empty()) continue;
    if (key == "format") {
      std::string version;
      ss >> format >> version;
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
        fail("unknown format '" + format + "'");
    } else if (key == "element") {
      finishElement();
      std::string name, count;
      ss >> name >> count;
      char* end = nullptr;
      const unsigned long long n = std::strtoull(count.c_str(), &end, 10);
      if (name.empty() || count.empty() || count[0] == '-' || *end != '\0' ||
          n > std::numeric_limits<std::uint32_t>::max())
        fail("bad element count '" + count + "'");
      current_count = static_cast<std::size_t>(n);
      current_element = name;
      element_min_bytes = 0;
      in_element = true;
    } else if (key == "property") {
      if (!in_element) fail("a property before any element");
      std::string type;
      ss >> type;
      if (type == "list") {
        // PCL's reader aborts (an assertion) on list properties of the vertex element whose
        // lengths differ from vertex to vertex (found by scripts/fuzz.sh); drl reads a vertex's
        // scalar x y z and normals only.
        if (current_element == "vertex")
          fail("a list property in the vertex element (only scalar properties are read)");
        std::string count_type, item_type;
        ss >> count_type >> item_type;
        const std::size_t length_bytes = d::plyTypeBytes(count_type);
        if (length_bytes == 0 || d::plyTypeBytes(item_type) == 0)
          fail("bad list property types '" + count_type + " " + item_type + "'");
        element_min_bytes += length_bytes;
      } else {
        const std::size_t bytes = d::plyTypeBytes(type);
        if (bytes == 0) fail("unknown property type '" + type + "'");
        element_min_bytes += bytes;
      }
    } else {
      fail("unexpected header line '" + line.substr(0, 40) + "'");
    }
  }
  if (!ended)
    throw Error("point cloud file '" + path + "' is not a valid PLY file (no end_header)");
  if (format.empty()) throw Error("point cloud file '" + path + "': no format line");
  finishElement();
  if (format == "ascii") {
    std::size_t rows = 0;
    while (rows < elements && std::getline(in, line))
      rows += line.find_first_not_of(" \t\r") != std::string::npos;
    if (rows < elements) {
      throw Error("point cloud file '" + path + "' is truncated (" + std::to_string(rows) +
                  " data lines for " + std::to_string(elements) + " elements)");
    }
  } else {
    const auto data_start = static_cast<std::size_t>(in.tellg());
    const auto file_size = static_cast<std::size_t>(std::filesystem::file_size(path));
    if (file_size < data_start || file_size - data_start < min_bytes) {
      throw Error("point cloud file '" + path + "' is truncated (" +
                  std::to_string(file_size - std::min(file_size, data_start)) +
                  " data bytes, the header's elements need at least " + std::to_string(min_bytes) +
                  ")");
    }
  }
}

}  // namespace drl
