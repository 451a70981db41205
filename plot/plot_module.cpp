// write_plot_png and plot_layout for the program: forwarded to libglovebake_plot.so, loaded on
// first use, so that only commands that draw pay for OpenImageIO's shared libraries. The module
// renders and encodes; the file is written here, by the program's own AtomicFile.

#include <mutex>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/load_module.h"
#include "plot/write_plot.h"

namespace glovebake {
namespace {

using LayoutFn = int (*)(const Plot*, std::vector<PanelLayout>*, std::string*);
using EncodeFn = int (*)(const Plot*, const char*, std::vector<unsigned char>*, std::string*);

struct Module {
  LayoutFn layout = nullptr;
  EncodeFn encode_png = nullptr;
  std::string problem;  // why it could not be loaded
};

Module load() {
  Module module;
  const LoadedModule loaded =
      load_module("plot", "GLOVEBAKE_PLOT_MODULE", GLOVEBAKE_BUILD_PLOT_MODULE,
                  {"glovebake_plot_layout", "glovebake_plot_encode_png"});
  module.problem = loaded.problem;
  module.layout = reinterpret_cast<LayoutFn>(module_symbol(loaded, "glovebake_plot_layout"));
  module.encode_png =
      reinterpret_cast<EncodeFn>(module_symbol(loaded, "glovebake_plot_encode_png"));
  return module;
}

const Module& plot_module() {
  static const Module module = load();  // thread-safe, once
  return module;
}

}  // namespace

std::vector<PanelLayout> plot_layout(const Plot& plot) {
  const Module& m = plot_module();
  if (!m.layout)
    throw OutputError("libglovebake_plot.so",
                      "cannot load the plotting module: tried " + m.problem);
  std::vector<PanelLayout> out;
  std::string error;
  if (m.layout(&plot, &out, &error) != 0) throw std::runtime_error("plot layout: " + error);
  return out;
}

void write_plot_png(const std::filesystem::path& path, const Plot& plot) {
  const Module& m = plot_module();
  if (!m.encode_png)
    throw OutputError(path.string(), "cannot load the plotting module: tried " + m.problem);
  std::vector<unsigned char> png;
  std::string error;
  const int status = m.encode_png(&plot, path.c_str(), &png, &error);
  if (status == 4) {
    const std::string prefix = path.string() + ": ";
    throw OutputError(path.string(),
                      error.rfind(prefix, 0) == 0 ? error.substr(prefix.size()) : error);
  }
  if (status != 0) throw std::runtime_error("plotting " + path.string() + ": " + error);
  // Encoded in memory, then written atomically: a failed write leaves nothing.
  AtomicFile file(path, true);
  file.stream().write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
  file.commit();
}

}  // namespace glovebake
