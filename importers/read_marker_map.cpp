#include "importers/read_marker_map.h"

#include <algorithm>
#include <cctype>

#include "importers/read_renames.h"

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
  importers::RenameRules rules;
  rules.format = "glovebake-markers/1";
  rules.key = "markers";
  rules.is_ours = [&](const std::string& name) { return is_template_marker(name, segments); };
  rules.not_ours = [](const std::string& name) {
    return "\"" + name +
           "\" is not a template marker (<segment>_<k>, k = 1, 2, 3, ..., the segment one of the "
           "template's: forearm, palm, ...)";
  };
  rules.kind = "marker";
  rules.advice = "map that one too";
  return {path.string(), importers::read_renames(path, rules)};
}

}  // namespace glovebake
