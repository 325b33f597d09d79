#pragma once
// A scope during which PCL's console prints nothing, for the PCL calls whose failures drl
// reports itself (as an Error, a Termination or a dropped keypoint): PCL's own messages would
// only repeat them, or flood the output once per point.

#include <pcl/console/print.h>

namespace drl::detail {

class PclConsoleQuiet {
 public:
  PclConsoleQuiet() : previous_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~PclConsoleQuiet() { pcl::console::setVerbosityLevel(previous_); }
  PclConsoleQuiet(const PclConsoleQuiet&) = delete;
  PclConsoleQuiet& operator=(const PclConsoleQuiet&) = delete;

 private:
  pcl::console::VERBOSITY_LEVEL previous_;
};

}  // namespace drl::detail
