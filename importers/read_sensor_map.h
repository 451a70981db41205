#pragma once
// A sensor map, `glovebake-sensors/1`: the template's sensor names → a glove's own (what
// `glovebake rig --sensors` renames the rig's sensors by; docs/formats.md).

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace glovebake {

struct SensorMap {
  std::string source;                                        // the map's file, for messages
  std::vector<std::pair<std::string, std::string>> renamed;  // template name → the glove's
};

/// {"format": "glovebake-sensors/1", "sensors": {"thumb_roll": "ThumbRotate", ...}}. Keys must
/// be among `known` (the template's sensors); values non-empty, not "time", unique, and not a
/// known name the map leaves in place. InputError (file, JSON pointer) otherwise.
SensorMap read_sensor_map(const std::filesystem::path& path,
                          std::span<const std::string_view> known);

}  // namespace glovebake
