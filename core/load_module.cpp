#include "core/load_module.h"

#include <dlfcn.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <filesystem>
#include <vector>

namespace glovebake {
namespace {

std::filesystem::path program_dir() {
  char buffer[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buffer, sizeof buffer - 1);
  if (n <= 0) return {};
  return std::filesystem::path(std::string(buffer, std::size_t(n))).parent_path();
}

}  // namespace

LoadedModule load_module(const std::string& name, const char* env_var,
                         const std::string& build_path,
                         std::initializer_list<const char*> symbols) {
  const std::string file = "libglovebake_" + name + ".so";
  std::vector<std::filesystem::path> candidates;
  if (const char* env = std::getenv(env_var)) candidates.emplace_back(env);
  if (const auto dir = program_dir(); !dir.empty()) {
    candidates.push_back(dir / "../lib/glovebake" / file);  // installed
    candidates.push_back(dir / ".." / name / file);         // build tree, from cli/
  }
  candidates.emplace_back(build_path);
  LoadedModule module;
  const auto tried = [&](const std::filesystem::path& path, const std::string& why) {
    module.problem += (module.problem.empty() ? "" : ", ") + path.string() + " (" + why + ")";
  };
  for (const auto& path : candidates) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      tried(path, "missing");
      continue;
    }
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      tried(path, ::dlerror());
      continue;
    }
    bool complete = true;
    for (const char* symbol : symbols) complete = complete && ::dlsym(handle, symbol) != nullptr;
    if (complete) {
      module.handle = handle;
      return module;
    }
    tried(path, "not a glovebake " + name + " module");
    ::dlclose(handle);
  }
  return module;
}

void* module_symbol(const LoadedModule& module, const char* symbol) {
  return module.handle ? ::dlsym(module.handle, symbol) : nullptr;
}

}  // namespace glovebake
