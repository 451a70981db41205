#include "exporter/write_examples.h"

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"

namespace glovebake {
namespace {

using Json = nlohmann::ordered_json;

std::string relative_to(const std::filesystem::path& dir, const std::filesystem::path& file) {
  const std::filesystem::path absolute = std::filesystem::absolute(file).lexically_normal();
  const std::filesystem::path relative = absolute.lexically_relative(dir);
  return (relative.empty() ? absolute : relative).generic_string();
}

}  // namespace

void write_examples(const std::filesystem::path& path, const ExamplesManifest& manifest) {
  const std::filesystem::path dir =
      std::filesystem::absolute(path).lexically_normal().parent_path();
  Json root = {{"format", "glovebake-examples/1"}, {"hand", relative_to(dir, manifest.hand)}};
  if (!manifest.columns.empty()) root["columns"] = relative_to(dir, manifest.columns);
  if (!manifest.time_unit.empty()) root["time_unit"] = manifest.time_unit;
  Json examples = Json::array();
  for (const ExamplesManifestEntry& e : manifest.examples) {
    Json entry = {{"name", e.name},
                  {"glove", relative_to(dir, e.glove)},
                  {"markers", relative_to(dir, e.markers)}};
    if (e.glove_window) entry["glove_window"] = {e.glove_window->first, e.glove_window->second};
    if (e.marker_frames) entry["marker_frames"] = {e.marker_frames->first, e.marker_frames->second};
    examples.push_back(std::move(entry));
  }
  root["examples"] = std::move(examples);
  AtomicFile file(path);
  file.stream() << root.dump(2) << '\n';
  file.commit();
}

}  // namespace glovebake
