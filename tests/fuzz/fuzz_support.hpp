#pragma once
// What every fuzz target shares: the input as a file in a scratch directory of this process
// (drl's readers take paths, as the programs call them), and the rule that a reader answers
// bad bytes with drl::Error and nothing else. Any other exception escaping a reader (a
// std::out_of_range, a yaml-cpp exception, std::bad_alloc from a size taken from a header) is
// a missing check: the target aborts, and libFuzzer saves the input.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <typeinfo>

#include "drl/core/error.hpp"

namespace drl::fuzz {

/// This process's scratch directory (under $TMPDIR, or /tmp), made on first use.
inline const std::filesystem::path& scratchDir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::filesystem::path d = std::filesystem::path(tmp && *tmp ? tmp : "/tmp") /
                              ("drl_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  // Removed when libFuzzer ends the run normally (after -runs); kept after a crash, with the
  // input that caused it. Registered after `dir` is made, so it runs before `dir` is destroyed.
  static const bool removed_at_exit = [] {
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    });
    return true;
  }();
  (void)removed_at_exit;
  return dir;
}

/// Writes `bytes` to `path` (replacing it); aborts when the write fails, since a harness that
/// reads a stale file tests nothing.
inline void writeFile(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz harness: cannot write '%s'\n", path.c_str());
    std::abort();
  }
}

inline std::string_view asText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// The input written to the scratch file `name`, for readers that take a path.
inline std::filesystem::path writeInput(const char* name, const std::uint8_t* data,
                                        std::size_t size) {
  std::filesystem::path path = scratchDir() / name;
  writeFile(path, asText(data, size));
  return path;
}

/// For a reader of two formats: the first byte chooses the file's name (even: `even`, odd:
/// `odd`), the rest is the file. Nothing for an empty input.
inline std::optional<std::filesystem::path> writeInputAs(const char* even, const char* odd,
                                                         const std::uint8_t* data,
                                                         std::size_t size) {
  if (size == 0) return std::nullopt;
  return writeInput(data[0] % 2 == 0 ? even : odd, data + 1, size - 1);
}

/// Runs `read`; drl::Error is the expected answer to bad bytes, anything else aborts.
template <class Read>
void expectOnlyDrlErrors(const char* reader, Read&& read) {
  try {
    read();
  } catch (const drl::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s threw a %s instead of drl::Error: %s\n", reader, typeid(e).name(),
                 e.what());
    std::abort();
  }
}

}  // namespace drl::fuzz
