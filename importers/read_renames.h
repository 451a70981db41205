#pragma once
// A rename file: `{"format": F, KEY: {"<template name>": "<their name>", ...}}`, what the sensor
// and marker maps are (read_sensor_map.h, read_marker_map.h): one reader, each map's own rules.

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace glovebake::importers {

struct RenameRules {
  std::string format;  // "glovebake-sensors/1"
  std::string key;     // "sensors": the object of renames, and "no sensors" when it is empty
  /// Whether a name is the template's; `not_ours` is the error for a key that is not.
  std::function<bool(const std::string&)> is_ours;
  std::function<std::string(const std::string&)> not_ours;
  /// The error for a new name the map refuses besides the shared rules, or "" (may be empty).
  std::function<std::string(const std::string&)> refused;
  /// How the error for a new name that is a template name left in place ends: "\"X\" is
  /// already a template <kind> the map keeps; <advice>".
  std::string kind, advice;
};

/// The renames in file order: keys the template's, values non-empty strings the rules allow, no
/// two keys to one name, and no new name that is a template name the map leaves in place (two
/// of one name). InputError (file, JSON pointer) otherwise.
std::vector<std::pair<std::string, std::string>> read_renames(const std::filesystem::path& path,
                                                              const RenameRules& rules);

}  // namespace glovebake::importers
