#include "importers/read_sensor_map.h"

#include <algorithm>

#include "importers/read_renames.h"

namespace glovebake {

SensorMap read_sensor_map(const std::filesystem::path& path,
                          std::span<const std::string_view> known) {
  importers::RenameRules rules;
  rules.format = "glovebake-sensors/1";
  rules.key = "sensors";
  rules.is_ours = [&](const std::string& name) {
    return std::find(known.begin(), known.end(), name) != known.end();
  };
  rules.not_ours = [&](const std::string& name) {
    std::string list;
    for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
    return "\"" + name + "\" is not a template sensor (" + list + ")";
  };
  rules.refused = [](const std::string& theirs) {
    return theirs == "time" ? std::string("\"time\" is reserved for the glove CSV's time column")
                            : std::string();
  };
  rules.kind = "sensor";
  rules.advice = "rename that one too";
  return {path.string(), importers::read_renames(path, rules)};
}

}  // namespace glovebake
