// libFuzzer target for read_trc (OpenSim TRC): any input must give marker data that keeps
// MarkerData's promises (sizes, present or missing samples, finite times), or throw InputError.
// read_trc takes a path, so each input goes through one scratch file per process.
#include <cstddef>
#include <cstdint>

#include "core/errors.h"
#include "importers/read_markers.h"
#include "tests/fuzz/fuzz_marker_checks.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const glovebake::fuzz::Scratch scratch("read_trc");
  const auto path = scratch.write("markers.trc", data, size);
  try {
    glovebake::fuzz::check_markers(glovebake::read_trc(path));
  } catch (const glovebake::InputError& error) {
    glovebake::fuzz::refused(error);
  }
  return 0;
}
