#pragma once
// Reader for binary (P5) and ASCII (P2) PGM images, 8 or 16 bit, as written by ROS map_saver.

#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include "drl/core/error.hpp"

namespace drl {

struct GrayImage {
  int width = 0;
  int height = 0;
  int max_value = 255;
  std::vector<std::uint16_t> pixels;  // row-major, row 0 is the top of the image
  std::uint16_t at(int x, int y) const {
    return pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                  static_cast<std::size_t>(x)];
  }
};

namespace detail {
// Reads the next header token, skipping whitespace and '#' comments.
inline bool nextPgmToken(std::istream& in, std::string& token) {
  token.clear();
  int c;
  while ((c = in.get()) != EOF) {
    if (c == '#') {
      while ((c = in.get()) != EOF && c != '\n') {
      }
    } else if (!std::isspace(c)) {
      token.push_back(static_cast<char>(c));
      break;
    }
  }
  while ((c = in.peek()) != EOF && !std::isspace(c) && c != '#')
    token.push_back(static_cast<char>(in.get()));
  return !token.empty();
}

inline int parsePgmInt(const std::string& token, const std::string& path, const char* what) {
  if (token.empty() || token.size() > 9) throw Error("PGM image '" + path + "': bad " + what);
  for (char ch : token) {
    if (!std::isdigit(static_cast<unsigned char>(ch))) {
      throw Error("PGM image '" + path + "': bad " + std::string(what) + " '" + token + "'");
    }
  }
  return std::stoi(token);
}
}  // namespace detail

inline GrayImage readPgm(const std::string& path) {
  // Only regular files: a FIFO or device named as the image could block or never end.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw Error("PGM image '" + path + "' is not a regular file");
  const auto file_size = std::filesystem::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (ec || !in) throw Error("cannot open PGM image '" + path + "'");
  std::string magic, tw, th, tm;
  if (!detail::nextPgmToken(in, magic) || (magic != "P5" && magic != "P2")) {
    throw Error("'" + path + "' is not a PGM image (expected P5 or P2 header)");
  }
  if (!detail::nextPgmToken(in, tw) || !detail::nextPgmToken(in, th) ||
      !detail::nextPgmToken(in, tm)) {
    throw Error("PGM image '" + path + "': truncated header");
  }
  GrayImage img;
  img.width = detail::parsePgmInt(tw, path, "width");
  img.height = detail::parsePgmInt(th, path, "height");
  img.max_value = detail::parsePgmInt(tm, path, "maximum value");
  if (img.width <= 0 || img.height <= 0 || img.max_value <= 0 || img.max_value > 65535) {
    throw Error("PGM image '" + path + "': invalid size or maximum value");
  }
  const std::size_t n = static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height);
  if (n > (std::size_t{1} << 32)) throw Error("PGM image '" + path + "': image too large");
  // The pixels must be in the file before memory is reserved for them: a 20-byte file whose
  // header claims 60000 x 60000 pixels took 10 GB and a minute to reject (issue 11). Binary
  // pixels take 1 or 2 bytes each, ASCII ones at least a digit and a separator.
  const auto header_end = in.tellg();
  const std::uint64_t remaining =
      header_end < 0 ? 0 : file_size - static_cast<std::uint64_t>(header_end);
  const std::uint64_t least = magic == "P5" ? 1 + n * (img.max_value > 255 ? 2 : 1) : 2 * n - 1;
  if (remaining < least)
    throw Error("PGM image '" + path + "': truncated pixel data (the header claims " +
                std::to_string(img.width) + " x " + std::to_string(img.height) +
                " pixels, the file holds only " + std::to_string(remaining) + " bytes after it)");
  img.pixels.resize(n);
  if (magic == "P5") {
    in.get();  // the single whitespace character after the header
    const bool wide = img.max_value > 255;
    std::vector<unsigned char> raw(n * (wide ? 2 : 1));
    in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size()));
    if (static_cast<std::size_t>(in.gcount()) != raw.size()) {
      throw Error("PGM image '" + path + "': truncated pixel data (expected " +
                  std::to_string(raw.size()) + " bytes, found " + std::to_string(in.gcount()) +
                  ")");
    }
    for (std::size_t i = 0; i < n; ++i) {
      img.pixels[i] =
          wide ? static_cast<std::uint16_t>((raw[2 * i] << 8) | raw[2 * i + 1]) : raw[i];
    }
  } else {
    std::string tok;
    for (std::size_t i = 0; i < n; ++i) {
      if (!detail::nextPgmToken(in, tok))
        throw Error("PGM image '" + path + "': truncated pixel data");
      img.pixels[i] = static_cast<std::uint16_t>(detail::parsePgmInt(tok, path, "pixel value"));
    }
  }
  for (auto p : img.pixels) {
    if (p > img.max_value) throw Error("PGM image '" + path + "': pixel above the maximum value");
  }
  return img;
}

}  // namespace drl
