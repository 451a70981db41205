#include "core/input_file.h"

#include <system_error>

#include "core/errors.h"

namespace glovebake {

void check_input_file(const std::filesystem::path& path) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (std::filesystem::is_regular_file(status)) return;
  const std::string source = path.string();
  if (std::filesystem::is_directory(status)) throw InputError(source, "", "is a directory");
  if (!std::filesystem::exists(status)) {
    // status() fails for a missing file and for one it may not look at (EACCES): say which.
    if (error && error != std::errc::no_such_file_or_directory &&
        error != std::errc::not_a_directory)
      throw InputError(source, "", "cannot read: " + error.message());
    throw InputError(source, "", "no such file");
  }
  throw InputError(source, "", "not a regular file");
}

}  // namespace glovebake
