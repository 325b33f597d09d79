#pragma once
// PNG files through libpng (8-bit grey or RGB). A file is written to a temporary name beside the
// target and renamed over it only once libpng and the C library reported every byte written,
// so a failed write never leaves a partial PNG where a complete one is expected.

#include <png.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "drl/core/error.hpp"

namespace drl::eval {

enum class PngFormat {
  Gray,  ///< one byte per pixel
  Rgb    ///< three bytes per pixel, R G B
};

inline int pngChannels(PngFormat format) { return format == PngFormat::Gray ? 1 : 3; }

namespace detail {

/// A temporary file name next to `path`, unique within this machine for this process.
inline std::string pngTemporaryName(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp." + std::to_string(static_cast<long>(::getpid())) + "." +
         std::to_string(counter++);
}

}  // namespace detail

/// Writes an 8-bit image, rows top to bottom. Throws drl::Error naming `path` when the image
/// does not match its size, or the file cannot be created, written or renamed into place.
inline void writePng(const std::string& path, int width, int height,
                     const std::vector<std::uint8_t>& pixels, PngFormat format = PngFormat::Rgb) {
  if (width <= 0 || height <= 0) {
    throw Error("PNG '" + path + "': image size must be positive");
  }
  const auto channels = static_cast<std::size_t>(pngChannels(format));
  if (pixels.size() !=
      static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * channels) {
    throw Error("PNG '" + path + "': pixel buffer does not match the image size");
  }
  const std::string temporary = detail::pngTemporaryName(path);
  // "x": never reuse an existing file (a stale temporary of another process).
  std::FILE* f = std::fopen(temporary.c_str(), "wbx");
  if (f == nullptr) {
    throw Error("cannot write PNG file '" + path + "': " + std::strerror(errno));
  }
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width);
  image.height = static_cast<png_uint_32>(height);
  image.format = format == PngFormat::Gray ? PNG_FORMAT_GRAY : PNG_FORMAT_RGB;
  const bool encoded =
      png_image_write_to_stdio(&image, f, 0, pixels.data(),
                               static_cast<png_int_32>(static_cast<std::size_t>(width) * channels),
                               nullptr) != 0;
  std::string failure = encoded ? std::string() : std::string(image.message);
  png_image_free(&image);
  if (failure.empty() && std::fflush(f) != 0) failure = std::strerror(errno);
  if (std::fclose(f) != 0 && failure.empty()) failure = std::strerror(errno);
  std::error_code ec;
  if (!failure.empty()) {
    std::filesystem::remove(temporary, ec);
    throw Error("error writing PNG file '" + path + "': " + failure);
  }
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw Error("cannot write PNG file '" + path + "': " + ec.message());
  }
}

}  // namespace drl::eval
