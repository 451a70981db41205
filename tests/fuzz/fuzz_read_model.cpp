// libFuzzer target for read_model: any model JSON must give a model with one table and one
// completion model per segment of a rig that keeps the HandRig invariants, or throw InputError
// (rebuilding the completion tables included: their preconditions are the reader's to check).
#include <cstddef>
#include <cstdint>

#include "core/errors.h"
#include "importers/read_model.h"
#include "tests/fuzz/fuzz_rig_checks.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const glovebake::fuzz::Scratch scratch("read_model");
  const auto path = scratch.write("model.json", data, size);
  try {
    const glovebake::HandModel model = glovebake::read_model(path);
    glovebake::fuzz::check_rig(model.rig);
    GLOVEBAKE_FUZZ_CHECK(model.tables.size() == model.rig.segments.size());
    GLOVEBAKE_FUZZ_CHECK(model.completion.segments.size() == model.rig.segments.size());
    GLOVEBAKE_FUZZ_CHECK(model.completion.sensor_count == model.rig.sensors.size());
    GLOVEBAKE_FUZZ_CHECK(model.sensor_ranges.size() == model.rig.sensors.size());
  } catch (const glovebake::InputError& error) {
    glovebake::fuzz::refused(error);
  }
  return 0;
}
