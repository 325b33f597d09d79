#pragma once
// A binary cache file of precomputed data (drl/pipeline/map_cache.hpp keeps prepared maps in
// it): a header naming what the file holds (`kind`), the 64-bit key of everything the data was
// computed from, the payload's size and checksum, then the payload as a sequence of typed
// sections. A file of another kind, key or format version is Stale; one whose size, section
// lengths or checksum do not add up is Corrupt. Sections are read straight into their
// destination, and no section is allocated beyond what the file really holds, so a damaged
// header cannot make a reader reserve gigabytes. Files are written to a temporary file and
// renamed, so a reader (or a second writer) never sees a half-written cache.
//
// Native byte order: a cache is a local acceleration file, never exchanged between machines
// (a file from a machine of the other endianness fails its checksum and is rebuilt).

#include <unistd.h>

#include <Eigen/Core>
#include <array>
#include <bit>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"

namespace drl {

/// Types a cache section may hold: trivially copyable ones, and Eigen's fixed-size vectors
/// (plain arrays of their scalar, though Eigen gives them a user-defined copy constructor).
template <class T>
inline constexpr bool kCacheable = std::is_trivially_copyable_v<T>;
template <class S, int Rows, int Options, int MaxRows>
inline constexpr bool kCacheable<Eigen::Matrix<S, Rows, 1, Options, MaxRows, 1>> =
    Rows > 0 && sizeof(Eigen::Matrix<S, Rows, 1, Options, MaxRows, 1>) == Rows * sizeof(S);

/// A 64-bit FNV-1a-style hash over 64-bit words: a key for cache files, not a cryptographic
/// hash. About a cycle per byte, so a 10 MB payload checks in milliseconds. The digest depends
/// only on the bytes, not on how they were split between calls (the reader hashes section by
/// section what the writer hashed in one piece).
class CacheHash {
 public:
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    while (n > 0 && pending_count_ > 0 && pending_count_ < 8) {
      pending_[pending_count_++] = *p++;
      --n;
      if (pending_count_ == 8) flushPending();
    }
    for (; n >= 8; n -= 8, p += 8) {
      std::uint64_t w;
      std::memcpy(&w, p, 8);
      mix(w);
    }
    for (; n > 0; --n) {
      pending_[pending_count_++] = *p++;
      if (pending_count_ == 8) flushPending();
    }
  }
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof v);
  }
  template <class T>
  void array(const std::vector<T>& v) {
    static_assert(kCacheable<T>);
    value(static_cast<std::uint64_t>(v.size()));
    bytes(v.data(), v.size() * sizeof(T));
  }
  void text(std::string_view s) {
    value(static_cast<std::uint64_t>(s.size()));
    bytes(s.data(), s.size());
  }
  std::uint64_t digest() const {
    CacheHash tail = *this;
    for (std::size_t i = 0; i < tail.pending_count_; ++i) tail.mix(tail.pending_[i]);
    tail.mix(pending_count_);
    return tail.h_;
  }

 private:
  void mix(std::uint64_t w) {
    h_ ^= w;
    h_ *= 1099511628211ull;
  }
  void flushPending() {
    std::uint64_t w;
    std::memcpy(&w, pending_.data(), 8);
    mix(w);
    pending_count_ = 0;
  }
  std::uint64_t h_ = 1469598103934665603ull;
  std::array<unsigned char, 8> pending_{};
  std::size_t pending_count_ = 0;
};

/// What a cache file was, when read.
enum class CacheRead { Ok, Missing, Stale, Corrupt };

namespace cache_detail {

inline constexpr std::array<char, 8> kMagic = {'D', 'R', 'L', 'C', 'A', 'C', 'H', 'E'};
inline constexpr std::uint32_t kFormatVersion = 1;
inline constexpr std::size_t kKindBytes = 32;

struct Header {
  std::array<char, 8> magic;
  std::uint32_t format_version;
  std::uint32_t reserved;
  std::array<char, kKindBytes> kind;
  std::uint64_t key;
  std::uint64_t payload_bytes;
  std::uint64_t payload_hash;
};
static_assert(std::is_trivially_copyable_v<Header> && sizeof(Header) == 72);

struct SectionHeader {
  std::uint64_t count;
  std::uint32_t element_bytes;
  std::uint32_t reserved;
};

inline std::array<char, kKindBytes> kindField(std::string_view kind) {
  if (kind.empty() || kind.size() > kKindBytes)
    throw Error("cache file: kind '" + std::string(kind) + "' must have 1 to 32 characters");
  std::array<char, kKindBytes> out{};
  std::memcpy(out.data(), kind.data(), kind.size());
  return out;
}

}  // namespace cache_detail

/// Collects a cache file's sections, then writes the file atomically. Arrays are referred to,
/// not copied (a prepared map's cells are megabytes): what is passed to array() must stay
/// alive and unchanged until write().
class CacheWriter {
 public:
  CacheWriter(std::string_view kind, std::uint64_t key)
      : kind_(cache_detail::kindField(kind)), key_(key) {}

  /// A single value, copied (it may be a temporary).
  template <class T>
  void value(const T& v) {
    static_assert(kCacheable<T>);
    auto copy = std::make_shared<T>(v);
    section(copy.get(), 1, sizeof(T));
    owned_.push_back(std::move(copy));
  }
  template <class T>
  void array(const std::vector<T>& v) {
    static_assert(kCacheable<T>);
    section(v.data(), v.size(), sizeof(T));
  }

  /// Writes header and payload to `path` through a temporary file in the same directory and a
  /// rename. Throws drl::Error naming the file on any failure (the temporary is removed).
  void write(const std::filesystem::path& path) const {
    cache_detail::Header h{};
    h.magic = cache_detail::kMagic;
    h.format_version = cache_detail::kFormatVersion;
    h.kind = kind_;
    h.key = key_;
    CacheHash hash;
    std::uint64_t payload_bytes = 0;
    for (const Piece& piece : pieces_) {
      hash.bytes(piece.data, piece.bytes);
      payload_bytes += piece.bytes;
    }
    h.payload_bytes = payload_bytes;
    h.payload_hash = hash.digest();

    std::random_device entropy;
    const std::filesystem::path temporary =
        path.string() + ".tmp" + std::to_string(::getpid()) + "-" + std::to_string(entropy());
    const auto fail = [&](const std::string& what) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      return Error("cache file '" + path.string() + "': " + what);
    };
    std::FILE* f = std::fopen(temporary.c_str(), "wb");
    if (f == nullptr) throw fail(std::string("cannot create: ") + std::strerror(errno));
    bool written = std::fwrite(&h, sizeof h, 1, f) == 1;
    for (const Piece& piece : pieces_)
      written = written && (piece.bytes == 0 || std::fwrite(piece.data, piece.bytes, 1, f) == 1);
    written = written && std::fflush(f) == 0;
    const int write_errno = errno;
    if (std::fclose(f) != 0 || !written)
      throw fail(std::string("write failed: ") + std::strerror(written ? errno : write_errno));
    std::error_code ec;
    std::filesystem::rename(temporary, path, ec);
    if (ec) throw fail("cannot rename the written file into place: " + ec.message());
  }

  /// Sections of owned temporaries (e.g. a structure's state converted for the file) are
  /// kept here until write().
  template <class T>
  void ownedArray(std::vector<T> v) {
    owned_.push_back(std::make_shared<std::vector<T>>(std::move(v)));
    array(*std::static_pointer_cast<std::vector<T>>(owned_.back()));
  }

 private:
  struct Piece {
    const void* data;
    std::size_t bytes;
  };
  void section(const void* data, std::size_t count, std::size_t element_bytes) {
    headers_.push_back(std::make_unique<cache_detail::SectionHeader>(
        cache_detail::SectionHeader{count, static_cast<std::uint32_t>(element_bytes), 0}));
    pieces_.push_back({headers_.back().get(), sizeof(cache_detail::SectionHeader)});
    pieces_.push_back({data, count * element_bytes});
  }

  std::array<char, cache_detail::kKindBytes> kind_;
  std::uint64_t key_;
  std::vector<Piece> pieces_;
  std::vector<std::unique_ptr<cache_detail::SectionHeader>> headers_;
  std::vector<std::shared_ptr<void>> owned_;
};

/// Reads a cache file section by section, in the order they were written. open() checks the
/// header against the expected kind and key; each get() checks its section's type and length
/// against what remains of the file; finish() checks the checksum over everything read. Any
/// false return leaves the reason in why().
class CacheReader {
 public:
  CacheRead open(const std::filesystem::path& path, std::string_view kind, std::uint64_t key) {
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status)) return result(CacheRead::Missing, "no cache file");
    if (!std::filesystem::is_regular_file(status))
      return result(CacheRead::Corrupt, "not a regular file");
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) return result(CacheRead::Corrupt, "cannot stat: " + ec.message());
    in_.open(path, std::ios::binary);
    if (!in_) return result(CacheRead::Corrupt, "cannot open for reading");
    cache_detail::Header h{};
    if (size < sizeof h || !in_.read(reinterpret_cast<char*>(&h), sizeof h))
      return result(CacheRead::Corrupt, "shorter than its header");
    if (h.magic != cache_detail::kMagic)
      return result(CacheRead::Corrupt, "not a drl cache file (bad magic)");
    if (h.format_version != cache_detail::kFormatVersion)
      return result(CacheRead::Stale, "file format version " + std::to_string(h.format_version) +
                                          ", expected " +
                                          std::to_string(cache_detail::kFormatVersion));
    if (h.kind != cache_detail::kindField(kind)) {
      const std::string found(h.kind.data(), strnlen(h.kind.data(), h.kind.size()));
      return result(CacheRead::Stale,
                    "holds '" + found + "', expected '" + std::string(kind) + "'");
    }
    if (h.key != key)
      return result(CacheRead::Stale, "computed from another map or other parameters");
    if (h.payload_bytes != size - sizeof h)
      return result(CacheRead::Corrupt, "size " + std::to_string(size) +
                                            " bytes does not match its header (truncated or "
                                            "overwritten)");
    remaining_ = h.payload_bytes;
    expected_hash_ = h.payload_hash;
    return result(CacheRead::Ok, "");
  }

  template <class T>
  bool value(T& out) {
    static_assert(kCacheable<T>);
    std::uint64_t count = 0;
    if (!sectionHeader(sizeof(T), count)) return false;
    if (count != 1) return corrupt("a value section holds " + std::to_string(count) + " values");
    return payload(&out, sizeof(T));
  }
  /// A section into `out` (resized to the section's count, which the file's size bounds).
  template <class T>
  bool array(std::vector<T>& out) {
    static_assert(kCacheable<T>);
    std::uint64_t count = 0;
    if (!sectionHeader(sizeof(T), count)) return false;
    out.resize(static_cast<std::size_t>(count));
    return payload(out.data(), out.size() * sizeof(T));
  }

  /// True when every byte was read and the checksum matches.
  bool finish() {
    if (remaining_ != 0)
      return corrupt(std::to_string(remaining_) + " bytes left after the last section");
    if (hash_.digest() != expected_hash_) return corrupt("checksum mismatch");
    return true;
  }

  const std::string& why() const { return why_; }

 private:
  CacheRead result(CacheRead r, std::string why) {
    why_ = std::move(why);
    return r;
  }
  bool corrupt(const std::string& what) {
    why_ = what;
    return false;
  }
  bool payload(void* data, std::size_t n) {
    if (n > remaining_) return corrupt("a section runs past the end of the file");
    if (n != 0 && !in_.read(static_cast<char*>(data), static_cast<std::streamsize>(n)))
      return corrupt("read error");
    hash_.bytes(data, n);
    remaining_ -= n;
    return true;
  }
  bool sectionHeader(std::size_t element_bytes, std::uint64_t& count) {
    cache_detail::SectionHeader s{};
    if (!payload(&s, sizeof s)) return false;
    if (s.element_bytes != element_bytes)
      return corrupt("a section of " + std::to_string(s.element_bytes) + "-byte elements where " +
                     std::to_string(element_bytes) + " were expected");
    if (s.count > remaining_ / element_bytes)
      return corrupt("a section claims " + std::to_string(s.count) +
                     " elements, more than the file holds");
    count = s.count;
    return true;
  }

  std::ifstream in_;
  std::uint64_t remaining_ = 0;
  std::uint64_t expected_hash_ = 0;
  CacheHash hash_;
  std::string why_;
};

}  // namespace drl
