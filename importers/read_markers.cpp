#include "importers/read_markers.h"

#include <cctype>
#include <string>

#include "core/errors.h"
#include "core/file_name.h"
#include "core/input_file.h"

namespace glovebake {

MarkerData read_markers(const std::filesystem::path& path) {
  check_input_file(path);  // a folder has no extension to go by: say what it is
  const std::string ext = lower_extension(path);
  if (ext == ".trc") return read_trc(path);
  if (ext == ".csv") return read_marker_csv(path);
  if (ext == ".c3d") return read_c3d(path);
  throw InputError(path.string(), "",
                   "unknown marker file extension \"" + path.extension().string() +
                       "\" (expected .trc, .csv or .c3d)");
}

}  // namespace glovebake
