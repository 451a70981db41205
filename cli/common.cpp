#include "cli/common.h"

#include <algorithm>
#include <cctype>

#include "core/errors.h"

namespace glovebake::cli {
namespace {

// 'text' for the shell (POSIX single quotes).
std::string shell_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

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
  std::string ext = std::filesystem::path(out).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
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

std::string blender_command(const std::filesystem::path& glb) {
  std::string file;  // a Python string literal
  for (char c : std::filesystem::absolute(glb).lexically_normal().string())
    file += (c == '\\' || c == '\'') ? std::string("\\") + c : std::string(1, c);
  // Inside the shell's double quotes only these four are special.
  std::string expression;
  for (char c :
       "import bpy; bpy.ops.import_scene.gltf(filepath='" + file + "', import_shading='SMOOTH')") {
    if (c == '"' || c == '\\' || c == '$' || c == '`') expression += '\\';
    expression += c;
  }
  std::string command;
  const std::filesystem::path draco = blender_draco_library();
  if (!draco.empty())
    command += "BLENDER_EXTERN_DRACO_LIBRARY_PATH=" + shell_quoted(draco.string()) + " ";
  return command + "blender --python-expr \"" + expression + "\"";
}

}  // namespace glovebake::cli
