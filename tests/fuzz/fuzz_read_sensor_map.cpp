// libFuzzer target for read_sensor_map: any sensor map JSON must rename template sensors only,
// each once, to unique non-empty names other than "time" that leave the rig's sensors unique, or
// throw InputError.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <set>
#include <string>

#include "core/errors.h"
#include "core/hand_template.h"
#include "importers/read_sensor_map.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const glovebake::fuzz::Scratch scratch("read_sensor_map");
  const auto path = scratch.write("sensors.json", data, size);
  const auto known = glovebake::template_sensors();
  try {
    const glovebake::SensorMap map = glovebake::read_sensor_map(path, known);
    GLOVEBAKE_FUZZ_CHECK(!map.renamed.empty());
    std::set<std::string> sensors(known.begin(), known.end());
    for (const auto& [ours, theirs] : map.renamed) {
      GLOVEBAKE_FUZZ_CHECK(std::find(known.begin(), known.end(), ours) != known.end());
      GLOVEBAKE_FUZZ_CHECK(!theirs.empty() && theirs != "time");
      sensors.erase(ours);
    }
    for (const auto& [ours, theirs] : map.renamed)
      GLOVEBAKE_FUZZ_CHECK(sensors.insert(theirs).second);  // the rig's sensors stay unique
  } catch (const glovebake::InputError& error) {
    glovebake::fuzz::refused(error);
  }
  return 0;
}
