// libFuzzer target for read_glove_csv: any input must give a take whose columns fit its times
// (never decreasing, finite), or throw InputError. Inputs stay far below the size the reader
// splits across threads (1 MiB per thread), so this is the one-thread parse.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "core/errors.h"
#include "importers/read_glove_csv.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const glovebake::fuzz::Scratch scratch("read_glove_csv");
  const auto path = scratch.write("take.csv", data, size);
  try {
    const glovebake::GloveTake take = glovebake::read_glove_csv(path);
    GLOVEBAKE_FUZZ_CHECK(take.frame_count() > 0);
    GLOVEBAKE_FUZZ_CHECK(take.values.size() == take.frame_count() * take.sensor_count());
    GLOVEBAKE_FUZZ_CHECK(std::is_sorted(take.times_s.begin(), take.times_s.end()));
    GLOVEBAKE_FUZZ_CHECK(std::all_of(take.times_s.begin(), take.times_s.end(),
                                     [](double t) { return std::isfinite(t); }));
    GLOVEBAKE_FUZZ_CHECK(std::none_of(take.values.begin(), take.values.end(),
                                      [](double v) { return std::isinf(v); }));
  } catch (const glovebake::InputError& error) {
    glovebake::fuzz::refused(error);
  }
  return 0;
}
