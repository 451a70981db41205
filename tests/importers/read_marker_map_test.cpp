// Marker maps (`rig --marker-map`): the template's marker names → a marker set's own labels, read
// in file order, swaps allowed; every mistake named by its JSON pointer.

#include "importers/read_marker_map.h"

#include <gtest/gtest.h>

#include <string>
#include <string_view>
#include <vector>

#include "core/errors.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::TempDir;

const std::vector<std::string_view> kSegments = {"forearm", "palm", "palm_ulnar"};

MarkerMap read(const TempDir& dir, const std::string& markers) {
  return read_marker_map(
      dir.write("map.json", R"({"format": "glovebake-markers/1", "markers": )" + markers + "}"),
      kSegments);
}

TEST(ReadMarkerMap, RenamesAndSwaps) {
  TempDir dir;
  MarkerMap map = read(dir, R"({"forearm_1": "RFA1", "palm_ulnar_3": "Hand:PU3"})");
  ASSERT_EQ(map.renamed.size(), 2u);
  EXPECT_EQ(map.renamed[0], (std::pair<std::string, std::string>("forearm_1", "RFA1")));
  EXPECT_EQ(map.renamed[1], (std::pair<std::string, std::string>("palm_ulnar_3", "Hand:PU3")));
  EXPECT_EQ(map.source, (dir / "map.json").string());
  map = read(dir, R"({"palm_1": "palm_2", "palm_2": "palm_1"})");  // stuck on the other way round
  EXPECT_EQ(map.renamed.size(), 2u);
  map = read(dir, R"({"forearm_4": "RFA4"})");  // a fourth marker is allowed
  EXPECT_EQ(map.renamed.size(), 1u);
}

TEST(ReadMarkerMap, TemplateMarkerNames) {
  for (const char* yes : {"forearm_1", "palm_ulnar_3", "palm_12"})
    EXPECT_TRUE(is_template_marker(yes, kSegments)) << yes;
  for (const char* no : {"forearm", "forearm_", "forearm_0", "forearm_01", "forearm_x", "wrist_1",
                         "_1", "Hand:forearm_1", "forearm_1a"})
    EXPECT_FALSE(is_template_marker(no, kSegments)) << no;
}

TEST(ReadMarkerMap, EveryMistakeIsNamedByItsPointer) {
  TempDir dir;
  EXPECT_INPUT_ERROR(read(dir, R"({"forarm_1": "A"})"),
                     ":/markers/forarm_1: \"forarm_1\" is not a template marker");
  EXPECT_INPUT_ERROR(read(dir, R"({"forearm_0": "A"})"),
                     ":/markers/forearm_0: \"forearm_0\" is not");
  EXPECT_INPUT_ERROR(read(dir, R"({"forearm_1": ""})"), ":/markers/forearm_1: empty string");
  EXPECT_INPUT_ERROR(read(dir, R"({"forearm_1": 7})"), ":/markers/forearm_1:");
  EXPECT_INPUT_ERROR(read(dir, R"({"forearm_1": "X", "palm_1": "X"})"), "both map to \"X\"");
  EXPECT_INPUT_ERROR(read(dir, R"({"forearm_1": "palm_1"})"),
                     ":/markers/forearm_1: \"palm_1\" is already a template marker the map keeps");
  EXPECT_INPUT_ERROR(read(dir, R"({})"), ":/markers: no markers");
  EXPECT_INPUT_ERROR(
      read_marker_map(dir.write("bad.json", R"({"format": "glovebake-sensors/1", "markers": {}})"),
                      kSegments),
      ":/format:");
}

}  // namespace
}  // namespace glovebake
