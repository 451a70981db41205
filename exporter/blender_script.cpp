#include "exporter/blender_script.h"

#include "core/atomic_file.h"

namespace glovebake {

std::string_view blender_import_script() {
  static constexpr std::string_view kScript =
#include "blender_import_script.inc"
      ;
  return kScript;
}

void write_blender_import_script(const std::filesystem::path& path) {
  AtomicFile file(path);
  file.stream() << blender_import_script();
  file.commit();
}

}  // namespace glovebake
