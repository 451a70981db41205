// libFuzzer target for read_examples: any examples JSON must give one phi per sensor and one
// position per marker for each example, or throw InputError. The input is examples.json in a
// scratch folder holding tests/fuzz/fixtures/sample: the rig (hand.json, read once) and the
// glove CSVs and marker TRCs the seeds name.
#include <cstddef>
#include <cstdint>

#include "core/errors.h"
#include "importers/read_hand.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const glovebake::fuzz::Scratch scratch("read_examples", "sample");
  static const glovebake::HandRig rig = glovebake::read_hand(scratch.dir() / "hand.json");
  const auto path = scratch.write("examples.json", data, size);
  try {
    const glovebake::ExampleSet set = glovebake::read_examples(path, rig);
    GLOVEBAKE_FUZZ_CHECK(!set.examples.empty());
    for (const auto& example : set.examples) {
      GLOVEBAKE_FUZZ_CHECK(example.phi.size() == rig.sensors.size());
      GLOVEBAKE_FUZZ_CHECK(example.markers_mm.size() == rig.marker_names.size());
    }
  } catch (const glovebake::InputError& error) {
    glovebake::fuzz::refused(error);
  }
  return 0;
}
