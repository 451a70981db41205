#include "importers/read_marker_map.h"

#include <algorithm>
#include <cctype>

#include "importers/json_reader.h"

namespace glovebake {

bool is_template_marker(std::string_view name, std::span<const std::string_view> segments) {
  const std::size_t underscore = name.rfind('_');
  if (underscore == std::string_view::npos || underscore + 1 == name.size()) return false;
  const std::string_view segment = name.substr(0, underscore), k = name.substr(underscore + 1);
  if (k[0] == '0' || !std::all_of(k.begin(), k.end(), [](char c) {
        return std::isdigit(static_cast<unsigned char>(c));
      }))
    return false;
  return std::find(segments.begin(), segments.end(), segment) != segments.end();
}

MarkerMap read_marker_map(const std::filesystem::path& path,
                          std::span<const std::string_view> segments) {
  using importers::json;
  const importers::JsonReader reader(path);
  const json root = reader.parse();
  reader.format(root, "glovebake-markers/1");
  reader.only_keys(root, "", {"format", "markers"});
  const json& markers = reader.object(reader.member(root, "", "markers"), "/markers");
  if (markers.empty()) reader.fail("/markers", "no markers");
  MarkerMap map;
  map.source = path.string();
  for (auto it = markers.begin(); it != markers.end(); ++it) {
    const std::string pointer = "/markers/" + it.key();
    if (!is_template_marker(it.key(), segments))
      reader.fail(pointer, "\"" + it.key() +
                               "\" is not a template marker (<segment>_<k>, k = 1, 2, 3, ..., "
                               "the segment one of the template's: forearm, palm, ...)");
    std::string theirs = reader.string(it.value(), pointer);  // not empty
    for (const auto& [ours, mapped] : map.renamed) {
      if (mapped == theirs)
        reader.fail(pointer,
                    "\"" + it.key() + "\" and \"" + ours + "\" both map to \"" + theirs + "\"");
    }
    map.renamed.emplace_back(it.key(), std::move(theirs));
  }
  // A label may not be a template name that keeps its place: two markers of one name.
  for (const auto& [ours, theirs] : map.renamed) {
    if (!is_template_marker(theirs, segments)) continue;
    const std::string& name = theirs;  // clang 14 (make fuzz) cannot capture a structured binding
    const bool moved = std::any_of(map.renamed.begin(), map.renamed.end(),
                                   [&](const auto& r) { return r.first == name; });
    if (!moved)
      reader.fail("/markers/" + ours, "\"" + theirs +
                                          "\" is already a template marker the map keeps; "
                                          "map that one too");
  }
  return map;
}

}  // namespace glovebake
