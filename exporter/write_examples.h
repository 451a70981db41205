#pragma once
// The posture examples manifest, `glovebake-examples/1` (docs/formats.md), as a writer sees it.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace glovebake {

struct ExamplesManifestEntry {
  std::string name;
  std::filesystem::path glove;                            // the glove hold
  std::filesystem::path markers;                          // the marker capture of the same grasp
  std::optional<std::pair<double, double>> glove_window;  // seconds, as the file's time column
  std::optional<std::pair<long, long>> marker_frames;     // inclusive, numbered as the file does
};

struct ExamplesManifest {
  std::filesystem::path hand;
  std::filesystem::path columns;  // a column map for every hold; empty: none
  std::string time_unit;          // "s", "ms" or "us"; empty: not written (seconds)
  std::vector<ExamplesManifestEntry> examples;
};

/// Writes `manifest` to `path` (JSON, atomically), every path relative to path's folder with '/'
/// separators (absolute when it has no relative form) and the window bounds in shortest
/// round-trip form, so read_examples reads back exactly these windows. Throws OutputError.
void write_examples(const std::filesystem::path& path, const ExamplesManifest& manifest);

}  // namespace glovebake
