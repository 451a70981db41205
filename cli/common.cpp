#include "cli/common.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string_view>

#include "core/errors.h"
#include "core/file_name.h"
#include "core/shell_words.h"

namespace glovebake::cli {
namespace {

// The library the build makes (exporter/blender_draco), if the program still sits beside it.
std::filesystem::path blender_draco_library() {
#ifdef GLOVEBAKE_BLENDER_DRACO
  std::error_code error;
  const std::filesystem::path built = GLOVEBAKE_BLENDER_DRACO;
  if (std::filesystem::is_regular_file(built, error)) return built;
#endif
  return {};
}

}  // namespace

double parse_seconds(const std::string& option, const std::string& text) {
  std::string_view s = text;
  double factor = 1.0;
  if (s.ends_with("ms")) {
    factor = 1e-3;
    s.remove_suffix(2);
  } else if (s.ends_with("s")) {
    s.remove_suffix(1);
  }
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  double value = 0.0;
  auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (error != std::errc() || end != s.data() + s.size() || !(value > 0) || value * factor > 1e7) {
    throw UsageError(option + " expects a duration such as 2s, 1.5 or 500ms, not '" + text + "'");
  }
  return value * factor;
}

CompletionMethod parse_method_option(const std::optional<std::string>& text,
                                     CompletionMethod fallback) {
  if (!text) return fallback;
  auto method = parse_completion_method(*text);
  if (!method)
    throw UsageError("unknown --method '" + *text +
                     "' (auto, coupled, kinematic, linear, idw1, idw2)");
  return *method;
}

CalibrateOptions default_calibrate_options() {
  CalibrateOptions options;
  options.method = CompletionMethod::automatic;
  options.reject = RejectMode::automatic;
  return options;
}

void require_extension(const std::string& out, std::initializer_list<const char*> extensions) {
  const std::string ext = lower_extension(out);
  std::string list;
  for (const char* e : extensions) {
    if (ext == e) return;
    list += (list.empty() ? "" : " or ") + std::string(e);
  }
  throw UsageError("-o: cannot write '" + out + "': the output must end in " + list);
}

void refuse_existing(const std::filesystem::path& dir, std::initializer_list<const char*> files,
                     bool overwrite) {
  if (overwrite) return;
  for (const char* file : files) {
    std::error_code error;
    const std::filesystem::path path = dir / file;
    if (std::filesystem::exists(path, error)) {
      throw OutputError(path.string(),
                        "exists: a data set is there already (--overwrite replaces it)");
    }
  }
}

std::string blender_command(const std::filesystem::path& script, const std::filesystem::path& glb) {
  std::string command;
  const std::filesystem::path draco = blender_draco_library();
  if (!draco.empty())
    command += "BLENDER_EXTERN_DRACO_LIBRARY_PATH=" + shell_quoted(draco.string()) + " ";
  const auto absolute = [](const std::filesystem::path& p) {
    return shell_quoted(std::filesystem::absolute(p).lexically_normal().string());
  };
  return command + "blender --python " + absolute(script) + " -- " + absolute(glb) + " --clear";
}

int whole_number_option(const std::optional<double>& value, const std::string& option,
                        const std::string& what, int lo, int hi, int fallback) {
  if (!value) return fallback;
  if (*value < lo || *value > hi || *value != std::floor(*value))
    throw UsageError(option + ": a whole number of " + what + " from " + std::to_string(lo) +
                     " to " + std::to_string(hi));
  return int(*value);
}

void print_problems(std::span<const InputError> problems) {
  for (const InputError& problem : problems) std::cerr << "glovebake: " << problem.what() << "\n";
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

HandSide template_side_option(const std::optional<std::string>& text) {
  if (!text || *text == "right") return HandSide::right;
  if (*text == "left") return HandSide::left;
  throw UsageError("--template expects right or left, got '" + *text + "'");
}

}  // namespace glovebake::cli
