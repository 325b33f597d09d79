#pragma once
// Reader of drl datasets (format version 1, docs/dataset_format.md): the manifest, then every
// file it lists, each checked against the count the manifest gives. Compiled once, in the
// project's drl_replay library (tools/src/dataset_reader.cpp).

#include <string>
#include <vector>

#include "drl/replay/dataset_types.hpp"

namespace drl {

/// What of a dataset to read: a replay of one laser need not parse (and hold) the others.
struct DatasetSelection {
  std::vector<std::string> scan_topics;  // the laser topics to read; empty = every one
};

/// Reads a dataset directory (the scan topics `selection` names, or all). Throws drl::Error
/// naming the file and line on a missing, truncated or malformed file, and naming the topics
/// the dataset has when a selected one is not among them.
Dataset readDataset(const std::string& directory, const DatasetSelection& selection = {});

}  // namespace drl
