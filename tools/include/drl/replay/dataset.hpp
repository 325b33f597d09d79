#pragma once
// drl's on-disk dataset: what tools/rosbag_to_dataset writes from a ROS 1 bag and what the
// simulator writes from a map. The format is described in docs/dataset_format.md.
//
//   dataset_types.hpp   Dataset and its samples (cloud frames load lazily)
//   dataset_reader.hpp  readDataset
//   dataset_writer.hpp  writeDataset
//   dataset_text.hpp    line and token reading, number parsing (file and line in every error)
//   dataset_format.hpp  file names, headers and spellings shared by the reader and the writer

#include "drl/replay/dataset_reader.hpp"
#include "drl/replay/dataset_types.hpp"
#include "drl/replay/dataset_writer.hpp"
