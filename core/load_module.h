#pragma once
// glovebake's loadable modules (libglovebake_<name>.so): the parts that need heavy shared
// libraries (OpenImageIO, Embree), loaded by the first command that uses them so that no other
// command pays their start-up.

#include <initializer_list>
#include <string>

namespace glovebake {

struct LoadedModule {
  void* handle = nullptr;  // dlopen's, never closed; null when no candidate loaded
  std::string problem;     // the paths tried and why each failed
};

/// Loads libglovebake_<name>.so from, in turn: $<env_var>, <program>/../lib/glovebake/ (an
/// install), <program>/../<name>/ (the build tree, from cli/), `build_path`. A candidate counts
/// when it exports every one of `symbols`.
LoadedModule load_module(const std::string& name, const char* env_var,
                         const std::string& build_path, std::initializer_list<const char*> symbols);

/// A symbol of a loaded module (null when absent or not loaded).
void* module_symbol(const LoadedModule& module, const char* symbol);

}  // namespace glovebake
