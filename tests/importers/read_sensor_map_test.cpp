// Sensor maps (`rig --sensors`): renames of the template's sensors read in file order, swaps
// allowed; every mistake named by its JSON pointer.

#include "importers/read_sensor_map.h"

#include <gtest/gtest.h>

#include <string>
#include <string_view>
#include <vector>

#include "core/errors.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::TempDir;

const std::vector<std::string_view> kKnown = {"flex", "abd", "roll"};

SensorMap read(const TempDir& dir, const std::string& sensors) {
  return read_sensor_map(
      dir.write("map.json", R"({"format": "glovebake-sensors/1", "sensors": )" + sensors + "}"),
      kKnown);
}

TEST(ReadSensorMap, RenamesAndSwaps) {
  TempDir dir;
  SensorMap map = read(dir, R"({"flex": "Flexion", "roll": "Roll"})");
  ASSERT_EQ(map.renamed.size(), 2u);
  EXPECT_EQ(map.renamed[0], (std::pair<std::string, std::string>("flex", "Flexion")));
  EXPECT_EQ(map.renamed[1], (std::pair<std::string, std::string>("roll", "Roll")));
  EXPECT_EQ(map.source, (dir / "map.json").string());
  map = read(dir, R"({"flex": "abd", "abd": "flex"})");  // two channels the other way round
  EXPECT_EQ(map.renamed.size(), 2u);
}

TEST(ReadSensorMap, EveryMistakeIsNamedByItsPointer) {
  TempDir dir;
  const std::string file = (dir / "map.json").string();
  // (A fragment must outlive the macro's loop: a named string, not a temporary's c_str().)
  const std::string unknown =
      file + ":/sensors/flx: \"flx\" is not a template sensor (flex, abd, roll)";
  EXPECT_INPUT_ERROR(read(dir, R"({"flx": "F"})"), unknown.c_str());
  EXPECT_INPUT_ERROR(read(dir, R"({"flex": ""})"), ":/sensors/flex: empty string");
  EXPECT_INPUT_ERROR(read(dir, R"({"flex": "time"})"), ":/sensors/flex: \"time\" is reserved");
  EXPECT_INPUT_ERROR(read(dir, R"({"abd": "X", "flex": "X"})"), "both map to \"X\"");
  EXPECT_INPUT_ERROR(read(dir, R"({"flex": "abd"})"),
                     ":/sensors/flex: \"abd\" is already a template sensor the map keeps");
  EXPECT_INPUT_ERROR(read(dir, R"({"flex": 3})"), ":/sensors/flex: expected a string");
  EXPECT_INPUT_ERROR(read(dir, "{}"), ":/sensors: no sensors");
  EXPECT_INPUT_ERROR(
      read_sensor_map(dir.write("other.json", R"({"format": "glovebake-columns/1"})"), kKnown),
      "other.json:/format");
}

}  // namespace
}  // namespace glovebake
