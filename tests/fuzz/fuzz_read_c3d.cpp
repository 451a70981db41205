// libFuzzer target for read_c3d: any input must either decode or throw InputError.
// Built only with clang (see tests/CMakeLists.txt); run by hand, e.g.
//   mkdir corpus && fuzz_read_c3d -max_total_time=600 corpus/ tests/data/c3d/
// libFuzzer writes new inputs into the FIRST directory, so never put tests/data first.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/errors.h"
#include "importers/read_markers.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // read_c3d takes a path, so each input goes through one scratch file per process.
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("glovebake-fuzz-c3d-" + std::to_string(::getpid()) + ".c3d");
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    glovebake::read_c3d(path);
  } catch (const glovebake::InputError&) {
  }
  return 0;
}
