#pragma once
// A marker map, `glovebake-markers/1`: the template's marker names (`<segment>_<k>`) → the
// labels a studio's marker set uses (what `glovebake rig --marker-map` matches the reference
// capture by; docs/formats.md).

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace glovebake {

struct MarkerMap {
  std::string source;                                        // the map's file, for messages
  std::vector<std::pair<std::string, std::string>> renamed;  // template name → the capture's
};

/// {"format": "glovebake-markers/1", "markers": {"forearm_1": "RFA1", ...}}. Keys must be
/// `<segment>_<k>` with the segment among `segments` (the template's) and k a whole number
/// ≥ 1; values non-empty, unique, and not a template marker name the map leaves in place.
/// InputError (file, JSON pointer) otherwise.
MarkerMap read_marker_map(const std::filesystem::path& path,
                          std::span<const std::string_view> segments);

/// Whether `name` is `<segment>_<k>` (k ≥ 1) for one of `segments`.
bool is_template_marker(std::string_view name, std::span<const std::string_view> segments);

}  // namespace glovebake
