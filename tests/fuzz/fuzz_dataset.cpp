// libFuzzer target: a whole dataset directory (tools/include/drl/replay/dataset_reader.hpp,
// docs/dataset_format.md). The input is an archive of its text files: everything before the
// first marker line is dataset.txt, and each line "=== <relative path>" starts the next file
// (scans/front.txt, tf.txt, ...); the newline before a marker ends the file before it, so a
// binary cloud frame keeps its exact size. Marker paths are plain relative names (no "..", no
// leading
// '/'); others are skipped, so the harness never writes outside its scratch directory.
#include <string>
#include <system_error>

#include "drl/replay/dataset_reader.hpp"
#include "fuzz_support.hpp"

namespace {

bool isPlainRelative(std::string_view p) {
  if (p.empty() || p.front() == '/' || p.size() > 200) return false;
  for (std::size_t at = 0; at <= p.size();) {
    const std::size_t slash = std::min(p.find('/', at), p.size());
    const std::string_view part = p.substr(at, slash - at);
    if (part.empty() || part == "." || part == "..") return false;
    at = slash + 1;
  }
  return p.find('\0') == std::string_view::npos;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const fs::path dir = drl::fuzz::scratchDir() / "dataset";
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);

  const std::string_view input = drl::fuzz::asText(data, size);
  std::string_view name = "dataset.txt";
  std::size_t begin = 0;
  const auto flush = [&](std::size_t end) {
    if (!isPlainRelative(name)) return;
    const fs::path file = dir / std::string(name);
    fs::create_directories(file.parent_path(), ec);
    if (ec) return;  // a path through a file written before: nothing to write
    if (fs::is_directory(file, ec)) return;
    drl::fuzz::writeFile(file, input.substr(begin, end - begin));
  };
  for (std::size_t at = 0; at < input.size();) {
    const std::size_t eol = std::min(input.find('\n', at), input.size());
    const std::string_view line = input.substr(at, eol - at);
    if (line.starts_with("=== ")) {
      flush(at > begin ? at - 1 : at);  // the newline before a marker is not the file's
      name = line.substr(4);
      begin = std::min(eol + 1, input.size());
    }
    at = eol + 1;
  }
  flush(input.size());

  drl::fuzz::expectOnlyDrlErrors("readDataset", [&] {
    const drl::Dataset ds = drl::readDataset(dir.string());
    // Cloud frames are read one at a time, as a replay does.
    for (const auto& [topic, frames] : ds.clouds) {
      for (std::size_t i = 0; i < frames.size() && i < 4; ++i) (void)ds.loadCloud(topic, i);
    }
  });
  return 0;
}
