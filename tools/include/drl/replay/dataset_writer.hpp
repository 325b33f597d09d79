#pragma once
// Writer of drl datasets (format version 1, docs/dataset_format.md). Numbers go through
// std::to_chars: locale-independent, the same digits as printf "%.9g" for floats and "%.17g"
// for doubles, so what is written reads back bit-identical. Compiled once, in the project's
// drl_replay library (tools/src/dataset_writer.cpp).

#include <string>

#include "drl/replay/dataset_types.hpp"

namespace drl {

/// Writes a dataset directory (created if needed) in the format readDataset reads. Cloud frames
/// whose file is not already the one this directory needs (a dataset read elsewhere) are copied.
void writeDataset(const Dataset& dataset, const std::string& directory);

}  // namespace drl
