#pragma once
// Minimal PNG encoder (8-bit RGB, no interlace), so plots need no zlib or libpng dependency.
//
// The zlib stream (RFC 1950) holds either "stored" deflate blocks (RFC 1951 §3.2.4: the bytes as
// they are) or one block with the fixed Huffman code (RFC 1951 §3.2.6) fed by a greedy LZ77
// matcher with hash chains. Plots are mostly flat colour, so the fixed code alone shrinks them
// by one to two orders of magnitude; dynamic Huffman codes would gain little more.
// Chunks are framed as in the PNG specification (ISO/IEC 15948): length, type, data, CRC-32.

#include <array>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "drl/core/error.hpp"

namespace drl::eval {

enum class PngCompression {
  Stored,       ///< uncompressed deflate blocks
  FixedHuffman  ///< LZ77 + the fixed Huffman code
};

/// CRC-32 (ISO 3309 / ITU-T V.42, reflected polynomial 0xEDB88320) as used by PNG chunks.
inline std::uint32_t crc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc = 0) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1U) ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xFFU] ^ (crc >> 8);
  return ~crc;
}

/// Adler-32 (RFC 1950 §8), the zlib stream checksum.
inline std::uint32_t adler32(const std::uint8_t* data, std::size_t n) {
  constexpr std::uint32_t kMod = 65521;
  std::uint32_t a = 1;
  std::uint32_t b = 0;
  while (n > 0) {
    // 5552 is the largest block for which b cannot overflow 32 bits before the modulo.
    const std::size_t block = n < 5552 ? n : 5552;
    for (std::size_t i = 0; i < block; ++i) {
      a += data[i];
      b += a;
    }
    a %= kMod;
    b %= kMod;
    data += block;
    n -= block;
  }
  return (b << 16) | a;
}

namespace detail {

/// Deflate bit writer: fields are packed least significant bit first (RFC 1951 §3.1.1).
class BitWriter {
 public:
  explicit BitWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  void bits(std::uint32_t value, int count) {
    for (int i = 0; i < count; ++i) {
      acc_ |= ((value >> i) & 1U) << fill_;
      if (++fill_ == 8) flushByte();
    }
  }
  /// Huffman codes are defined most significant bit first, so they go out reversed.
  void code(std::uint32_t code, int length) {
    for (int i = length - 1; i >= 0; --i) bits((code >> i) & 1U, 1);
  }
  void finish() {
    if (fill_ > 0) flushByte();
  }

 private:
  void flushByte() {
    out_.push_back(static_cast<std::uint8_t>(acc_));
    acc_ = 0;
    fill_ = 0;
  }
  std::vector<std::uint8_t>& out_;
  std::uint32_t acc_ = 0;
  int fill_ = 0;
};

inline void fixedLiteral(BitWriter& w, unsigned symbol) {
  if (symbol < 144) {
    w.code(0x30 + symbol, 8);
  } else if (symbol < 256) {
    w.code(0x190 + (symbol - 144), 9);
  } else if (symbol < 280) {
    w.code(symbol - 256, 7);
  } else {
    w.code(0xC0 + (symbol - 280), 8);
  }
}

inline void fixedMatch(BitWriter& w, unsigned length, unsigned distance) {
  static constexpr unsigned kLenBase[29] = {3,  4,  5,  6,   7,   8,   9,   10,  11, 13,
                                            15, 17, 19, 23,  27,  31,  35,  43,  51, 59,
                                            67, 83, 99, 115, 131, 163, 195, 227, 258};
  static constexpr int kLenExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                        2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
  static constexpr unsigned kDistBase[30] = {
      1,   2,   3,   4,   5,   7,    9,    13,   17,   25,   33,   49,   65,    97,    129,
      193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
  static constexpr int kDistExtra[30] = {0, 0, 0, 0, 1, 1, 2, 2,  3,  3,  4,  4,  5,  5,  6,
                                         6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};
  int lc = 28;
  while (kLenBase[lc] > length) --lc;
  fixedLiteral(w, 257 + static_cast<unsigned>(lc));
  w.bits(length - kLenBase[lc], kLenExtra[lc]);
  int dc = 29;
  while (kDistBase[dc] > distance) --dc;
  w.code(static_cast<std::uint32_t>(dc), 5);
  w.bits(distance - kDistBase[dc], kDistExtra[dc]);
}

/// One final fixed-Huffman block: greedy LZ77 over a 32 KiB window, hash chains on 3 bytes.
inline void deflateFixed(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out) {
  constexpr std::size_t kWindow = 32768;
  constexpr std::size_t kMaxLength = 258;
  constexpr int kMaxChain = 32;  // bounded search: plots repeat exactly, long chains gain little
  constexpr std::size_t kHashSize = 1U << 15;
  std::vector<std::int64_t> head(kHashSize, -1);
  std::vector<std::int64_t> prev(kWindow, -1);
  const auto hash = [&](std::size_t i) {
    return ((static_cast<std::size_t>(data[i]) << 10) ^
            (static_cast<std::size_t>(data[i + 1]) << 5) ^ data[i + 2]) &
           (kHashSize - 1);
  };
  const auto insert = [&](std::size_t i) {
    if (i + 2 >= n) return;
    const std::size_t h = hash(i);
    prev[i % kWindow] = head[h];
    head[h] = static_cast<std::int64_t>(i);
  };

  BitWriter w(out);
  w.bits(1, 1);  // BFINAL
  w.bits(1, 2);  // BTYPE = 01, fixed Huffman codes
  std::size_t i = 0;
  while (i < n) {
    std::size_t best_len = 0;
    std::size_t best_dist = 0;
    if (i + 2 < n) {
      std::int64_t cand = head[hash(i)];
      const std::size_t limit = std::min(kMaxLength, n - i);
      for (int chain = 0; chain < kMaxChain && cand >= 0; ++chain) {
        const auto c = static_cast<std::size_t>(cand);
        if (i - c > kWindow - 1) break;
        std::size_t len = 0;
        while (len < limit && data[c + len] == data[i + len]) ++len;
        if (len > best_len) {
          best_len = len;
          best_dist = i - c;
          if (len == limit) break;
        }
        const std::int64_t next = prev[c % kWindow];
        if (next >= cand) break;  // the slot was recycled by a newer position
        cand = next;
      }
    }
    if (best_len >= 3) {
      fixedMatch(w, static_cast<unsigned>(best_len), static_cast<unsigned>(best_dist));
      for (std::size_t k = 0; k < best_len; ++k) insert(i + k);
      i += best_len;
    } else {
      fixedLiteral(w, data[i]);
      insert(i);
      ++i;
    }
  }
  fixedLiteral(w, 256);  // end of block
  w.finish();
}

inline void deflateStored(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out) {
  std::size_t pos = 0;
  do {
    const std::size_t len = std::min<std::size_t>(65535, n - pos);
    const bool final = pos + len == n;
    out.push_back(final ? 1 : 0);  // BFINAL, BTYPE = 00, padding to the byte boundary
    out.push_back(static_cast<std::uint8_t>(len & 0xFF));
    out.push_back(static_cast<std::uint8_t>(len >> 8));
    out.push_back(static_cast<std::uint8_t>(~len & 0xFF));
    out.push_back(static_cast<std::uint8_t>((~len >> 8) & 0xFF));
    out.insert(out.end(), data + pos, data + pos + len);
    pos += len;
  } while (pos < n);
}

inline void putBigEndian(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>((v >> s) & 0xFF));
}

inline void putChunk(std::vector<std::uint8_t>& out, const char type[5],
                     const std::vector<std::uint8_t>& data) {
  putBigEndian(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  putBigEndian(out, crc32(out.data() + start, out.size() - start));
}

}  // namespace detail

/// zlib stream (RFC 1950) of the data.
inline std::vector<std::uint8_t> zlibCompress(const std::uint8_t* data, std::size_t n,
                                              PngCompression compression) {
  std::vector<std::uint8_t> out{0x78, 0x01};  // deflate, 32 KiB window; 0x7801 % 31 == 0
  if (compression == PngCompression::Stored) {
    detail::deflateStored(data, n, out);
  } else {
    detail::deflateFixed(data, n, out);
  }
  detail::putBigEndian(out, adler32(data, n));
  return out;
}

/// PNG file bytes of an 8-bit RGB image, rows top to bottom, 3 bytes per pixel.
inline std::vector<std::uint8_t> encodePng(
    int width, int height, const std::vector<std::uint8_t>& rgb,
    PngCompression compression = PngCompression::FixedHuffman) {
  if (width <= 0 || height <= 0) throw Error("PNG: image size must be positive");
  const auto w = static_cast<std::size_t>(width);
  const auto h = static_cast<std::size_t>(height);
  if (rgb.size() != w * h * 3) throw Error("PNG: pixel buffer does not match the image size");
  // Scanlines, each prefixed by filter type 0 (None).
  std::vector<std::uint8_t> raw;
  raw.reserve(h * (w * 3 + 1));
  for (std::size_t y = 0; y < h; ++y) {
    raw.push_back(0);
    raw.insert(raw.end(), rgb.begin() + static_cast<std::ptrdiff_t>(y * w * 3),
               rgb.begin() + static_cast<std::ptrdiff_t>((y + 1) * w * 3));
  }
  std::vector<std::uint8_t> out{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<std::uint8_t> ihdr;
  detail::putBigEndian(ihdr, static_cast<std::uint32_t>(width));
  detail::putBigEndian(ihdr, static_cast<std::uint32_t>(height));
  ihdr.insert(ihdr.end(),
              {8, 2, 0, 0, 0});  // 8 bit, truecolour RGB, deflate, filter 0, no interlace
  detail::putChunk(out, "IHDR", ihdr);
  detail::putChunk(out, "IDAT", zlibCompress(raw.data(), raw.size(), compression));
  detail::putChunk(out, "IEND", {});
  return out;
}

inline void writePng(const std::string& path, int width, int height,
                     const std::vector<std::uint8_t>& rgb,
                     PngCompression compression = PngCompression::FixedHuffman) {
  const std::vector<std::uint8_t> bytes = encodePng(width, height, rgb, compression);
  std::ofstream f(path, std::ios::binary);
  if (!f) throw Error("cannot write PNG file '" + path + "'");
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!f) throw Error("error writing PNG file '" + path + "'");
}

}  // namespace drl::eval
