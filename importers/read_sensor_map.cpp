#include "importers/read_sensor_map.h"

#include <algorithm>

#include "importers/json_reader.h"

namespace glovebake {

SensorMap read_sensor_map(const std::filesystem::path& path,
                          std::span<const std::string_view> known) {
  using importers::json;
  const importers::JsonReader reader(path);
  const json root = reader.parse();
  reader.format(root, "glovebake-sensors/1");
  reader.only_keys(root, "", {"format", "sensors"});
  const json& sensors = reader.object(reader.member(root, "", "sensors"), "/sensors");
  if (sensors.empty()) reader.fail("/sensors", "no sensors");
  SensorMap map;
  map.source = path.string();
  const auto is_known = [&](const std::string& name) {
    return std::find(known.begin(), known.end(), name) != known.end();
  };
  for (auto it = sensors.begin(); it != sensors.end(); ++it) {
    const std::string pointer = "/sensors/" + it.key();
    if (!is_known(it.key())) {
      std::string list;
      for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      reader.fail(pointer, "\"" + it.key() + "\" is not a template sensor (" + list + ")");
    }
    std::string theirs = reader.string(it.value(), pointer);  // not empty
    if (theirs == "time")
      reader.fail(pointer, "\"time\" is reserved for the glove CSV's time column");
    for (const auto& [ours, mapped] : map.renamed) {
      if (mapped == theirs)
        reader.fail(pointer,
                    "\"" + it.key() + "\" and \"" + ours + "\" both map to \"" + theirs + "\"");
    }
    map.renamed.emplace_back(it.key(), std::move(theirs));
  }
  // A new name may not be a template name that keeps its place: two sensors of one name.
  for (const auto& [ours, theirs] : map.renamed) {
    if (!is_known(theirs)) continue;
    const std::string& name = theirs;  // clang 14 (make fuzz) cannot capture a structured binding
    const bool moved = std::any_of(map.renamed.begin(), map.renamed.end(),
                                   [&](const auto& r) { return r.first == name; });
    if (!moved)
      reader.fail("/sensors/" + ours, "\"" + theirs +
                                          "\" is already a template sensor the map keeps; "
                                          "rename that one too");
  }
  return map;
}

}  // namespace glovebake
