#pragma once
// drl_localize's loader of drl_localize_pcl.so (examples/pcl_parts.hpp says why the parts that
// need PCL are a module). Looked for next to the program (the build tree) and in the installed
// module directory relative to it (DRL_PCL_PARTS_RELATIVE_DIR, set by examples/CMakeLists.txt
// from the install layout), so an installed tree can be moved as a whole.
#include <dlfcn.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "drl/core/error.hpp"
#include "pcl_parts.hpp"

#ifndef DRL_PCL_PARTS_RELATIVE_DIR
#define DRL_PCL_PARTS_RELATIVE_DIR "../lib/drl"
#endif

namespace drl::examples {

namespace detail {

inline std::vector<std::filesystem::path> pclPartsCandidates() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path dir = ec ? std::filesystem::path(".") : exe.parent_path();
  return {dir / kPclPartsFile,
          (dir / DRL_PCL_PARTS_RELATIVE_DIR / kPclPartsFile).lexically_normal()};
}

inline const PclParts& loadPclParts() {
  std::string tried;
  for (const auto& path : pclPartsCandidates()) {
    if (!std::filesystem::exists(path)) {
      tried += "\n  " + path.string() + ": not there";
      continue;
    }
    // Kept loaded for the rest of the program: its code runs until main() returns.
    void* module = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (module == nullptr) {
      tried += "\n  " + path.string() + ": " + dlerror();
      continue;
    }
    using Entry = const PclParts* (*)();
    const auto entry = reinterpret_cast<Entry>(dlsym(module, kPclPartsSymbol));
    const PclParts* parts = entry ? entry() : nullptr;
    if (parts == nullptr || parts->version != kPclPartsVersion) {
      tried += "\n  " + path.string() + ": from another build of drl (version " +
               (parts ? std::to_string(parts->version) : std::string("unknown")) + ", expected " +
               std::to_string(kPclPartsVersion) + ")";
      dlclose(module);
      continue;
    }
    return *parts;
  }
  throw Error(std::string("this run needs PCL (a point-cloud map or global.method: features), "
                          "whose part of drl_localize is the module ") +
              kPclPartsFile + ", not usable here:" + tried +
              "\n(drl was built without PCL, or the installation is incomplete)");
}

}  // namespace detail

/// The module's table, loaded at the first call; throws drl::Error naming every place looked at.
inline const PclParts& pclParts() {
  static const PclParts& parts = detail::loadPclParts();
  return parts;
}

}  // namespace drl::examples
