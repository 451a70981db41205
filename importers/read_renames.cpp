#include "importers/read_renames.h"

#include <algorithm>

#include "importers/json_reader.h"

namespace glovebake::importers {

std::vector<std::pair<std::string, std::string>> read_renames(const std::filesystem::path& path,
                                                              const RenameRules& rules) {
  const JsonReader reader(path);
  const json root = reader.parse();
  reader.format(root, rules.format.c_str());
  reader.only_keys(root, "", {"format", rules.key.c_str()});
  const std::string top = "/" + rules.key;
  const json& renames = reader.object(reader.member(root, "", rules.key.c_str()), top);
  if (renames.empty()) reader.fail(top, "no " + rules.key);
  std::vector<std::pair<std::string, std::string>> renamed;
  for (auto it = renames.begin(); it != renames.end(); ++it) {
    const std::string pointer = top + "/" + it.key();
    if (!rules.is_ours(it.key())) reader.fail(pointer, rules.not_ours(it.key()));
    std::string theirs = reader.string(it.value(), pointer);  // not empty
    if (rules.refused) {
      if (const std::string why = rules.refused(theirs); !why.empty()) reader.fail(pointer, why);
    }
    for (const auto& [ours, mapped] : renamed) {
      if (mapped == theirs)
        reader.fail(pointer,
                    "\"" + it.key() + "\" and \"" + ours + "\" both map to \"" + theirs + "\"");
    }
    renamed.emplace_back(it.key(), std::move(theirs));
  }
  // A new name may not be a template name that keeps its place: two of one name.
  for (const auto& [ours, theirs] : renamed) {
    if (!rules.is_ours(theirs)) continue;
    const std::string& name = theirs;  // clang 14 (make fuzz) cannot capture a structured binding
    const bool moved =
        std::any_of(renamed.begin(), renamed.end(), [&](const auto& r) { return r.first == name; });
    if (!moved)
      reader.fail(top + "/" + ours, "\"" + theirs + "\" is already a template " + rules.kind +
                                        " the map keeps; " + rules.advice);
  }
  return renamed;
}

}  // namespace glovebake::importers
