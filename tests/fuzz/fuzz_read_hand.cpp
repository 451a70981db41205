// libFuzzer target for read_hand: any hand JSON must give a rig that keeps the HandRig
// invariants, or throw InputError. The input is hand.json in a scratch folder holding
// tests/fuzz/fixtures/sample (the reference markers and the mesh the seeds name).
#include <cstddef>
#include <cstdint>

#include "core/errors.h"
#include "importers/read_hand.h"
#include "tests/fuzz/fuzz_rig_checks.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const glovebake::fuzz::Scratch scratch("read_hand", "sample");
  const auto path = scratch.write("hand.json", data, size);
  try {
    glovebake::fuzz::check_rig(glovebake::read_hand(path));
  } catch (const glovebake::InputError& error) {
    glovebake::fuzz::refused(error);
  }
  return 0;
}
