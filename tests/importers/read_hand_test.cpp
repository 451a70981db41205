#include "importers/read_hand.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "exporter/write_markers.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::TempDir;

// Three segments, listed child first so the reader has to sort them.
const char* kHand = R"({
  "format": "glovebake-hand/1", "name": "test hand", "units": "mm",
  "sensors": ["s1", "s2"], "reference_markers": "ref.trc",
  "segments": [
    {"name": "finger", "parent": "palm", "sensor": "s2", "markers": ["f1", "f2", "f3"]},
    {"name": "arm", "parent": null, "markers": ["a1", "a2", "a3"], "mesh": "arm.ply"},
    {"name": "palm", "parent": "arm", "sensor": "s1", "markers": ["p1", "p2", "p3", "p4"]}
  ]})";

MarkerData reference_markers() {
  MarkerData data;
  data.labels = {"a1", "a2", "a3", "p1", "p2", "p3", "p4", "f1", "f2", "f3", "unused"};
  data.rate_hz = 100;
  data.times_s = {0.0, 0.01};
  for (int f = 0; f < 2; ++f) {
    for (std::size_t m = 0; m < data.labels.size(); ++m) {
      // Two frames 0.2 mm apart: the reference is their mean.
      data.positions_mm.emplace_back(10.0 * m + 0.2 * f, (m % 3) * 7.0, (m % 2) * 5.0);
    }
  }
  return data;
}

struct HandFiles {
  TempDir dir;
  std::filesystem::path hand;
  explicit HandFiles(const std::string& json = kHand) {
    write_trc(dir / "ref.trc", reference_markers());
    dir.write("arm.ply", "ply\n");  // read_hand only resolves and checks existence
    hand = dir.write("hand.json", json);
  }
};

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(ReadHand, ReadsRigSortedParentsFirst) {
  HandFiles files;
  HandRig rig = read_hand(files.hand);
  EXPECT_EQ(rig.name, "test hand");
  ASSERT_EQ(rig.segments.size(), 3u);
  EXPECT_EQ(rig.segments[0].name, "arm");
  EXPECT_EQ(rig.segments[0].parent, -1);
  EXPECT_EQ(rig.segments[0].sensor, -1);
  EXPECT_EQ(rig.segments[1].name, "palm");
  EXPECT_EQ(rig.segments[1].parent, 0);
  EXPECT_EQ(rig.segments[1].sensor, 0);
  EXPECT_EQ(rig.segments[2].name, "finger");
  EXPECT_EQ(rig.segments[2].parent, 1);
  EXPECT_EQ(rig.segments[2].sensor, 1);
  EXPECT_EQ(rig.segments[1].markers.size(), 4u);
  EXPECT_EQ(rig.segments[0].mesh_path, (files.dir / "arm.ply").string());
  EXPECT_TRUE(rig.segments[2].mesh_path.empty());
  ASSERT_EQ(rig.marker_names.size(), 10u);
  const int p2 = rig.find_marker("p2");
  ASSERT_GE(p2, 0);
  // p2 is label 4 of the file: mean of x = 40 and 40.2.
  EXPECT_NEAR(rig.reference_mm[p2].x(), 40.1, 1e-9);
  EXPECT_NEAR(rig.reference_mm[p2].y(), 7.0, 1e-9);
}

TEST(ReadHand, RejectsBadRigs) {
  struct Case {
    std::string from, to;
    std::vector<const char*> expected;
  };
  const std::vector<Case> cases = {
      {"glovebake-hand/1", "glovebake-hand/2", {"/format", "expected \"glovebake-hand/1\""}},
      {"\"units\": \"mm\"", "\"units\": \"inch\"", {"/units", "\"inch\""}},
      {"\"parent\": \"palm\"",
       "\"parent\": \"wrist\"",
       {"/segments/0/parent", "unknown parent \"wrist\""}},
      {"\"parent\": \"arm\"", "\"parent\": \"finger\"", {"/segments", "parent cycle"}},
      {"\"parent\": \"arm\"", "\"parent\": null", {"/segments/2/parent", "second root"}},
      {"\"name\": \"palm\"", "\"name\": \"arm\"", {"/segments/2/name", "\"arm\" appears twice"}},
      {"\"sensor\": \"s2\"", "\"sensor\": \"s9\"", {"/segments/0/sensor", "unknown sensor \"s9\""}},
      {"\"sensor\": \"s2\", ", "", {"/segments/0", "missing \"sensor\""}},
      {"[\"f1\", \"f2\", \"f3\"]",
       "[\"f1\", \"f2\"]",
       {"/segments/0/markers", "at least 3 markers"}},
      {"[\"f1\", \"f2\", \"f3\"]",
       "[\"f1\", \"f2\", \"f1\"]",
       {"/segments/0/markers/2", "listed twice"}},
      {"[\"f1\", \"f2\", \"f3\"]", "[\"f1\", \"f2\", \"zz\"]", {"ref.trc", "no marker \"zz\""}},
      {"\"arm.ply\"", "\"nothere.ply\"", {"/segments/1/mesh", "does not exist"}},
      {"\"sensors\": [\"s1\", \"s2\"]",
       "\"sensors\": [\"s1\", \"s1\"]",
       {"/sensors/1", "appears twice"}},
      {"\"name\": \"test hand\"", "\"name\": 5", {"/name", "expected a string"}},
      {"\"mesh\": \"arm.ply\"",
       "\"mesh\": \"arm.ply\", \"colour\": 1",
       {"/segments/1/colour", "unknown key"}},
      {"\"markers\": [\"a1\", \"a2\", \"a3\"]",
       "\"markers\": [\"a1\", \"a2\", \"a3\"], \"sensor\": \"s1\"",
       {"/segments/1/sensor", "root segment is not driven"}},
      {"\"reference_markers\": \"ref.trc\"", "\"reference_markers\": \"ref.xyz\"", {"ref.xyz"}},
      {"}\n  ]}", "}\n  ]", {"hand.json:byte", "invalid JSON"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    HandFiles files(replaced(kHand, c.from, c.to));
    try {
      read_hand(files.hand);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& error) {
      for (const char* fragment : c.expected) {
        EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) << error.what();
      }
    }
  }
}

// Fuzz finding (fuzz_read_model; JsonReader is shared): a number beyond double was an
// nlohmann out_of_range, not an InputError.
TEST(ReadHand, NumberOverflowIsAnInputError) {
  HandFiles files(replaced(kHand, R"("units": "mm")", R"("units": 1E+400)"));
  EXPECT_INPUT_ERROR(read_hand(files.hand), "hand.json:byte ", "number overflow parsing '1E+400'");
  TempDir dir;
  EXPECT_INPUT_ERROR(read_examples(dir.write("examples.json", "[-2e308]"), HandRig{}),
                     "examples.json:byte 7", "number overflow");
}

TEST(ReadHand, RejectsCollinearReferenceMarkers) {
  // f1..f3 are labels 7, 8, 9: place them on one line.
  HandFiles files;
  MarkerData data = reference_markers();
  for (std::size_t f = 0; f < 2; ++f) {
    for (int m = 7; m <= 9; ++m) data.at(f, m) = Eigen::Vector3d(m, 2.0 * m, 0.0);
  }
  write_trc(files.dir / "ref.trc", data);
  EXPECT_INPUT_ERROR(read_hand(files.hand), "/segments/0/markers", "collinear");
}

TEST(ReadHand, RejectsMarkerMissingInEveryReferenceFrame) {
  HandFiles files;
  MarkerData data = reference_markers();
  for (std::size_t f = 0; f < 2; ++f) data.at(f, 8) = Eigen::Vector3d::Constant(kMissing);
  write_trc(files.dir / "ref.trc", data);
  EXPECT_INPUT_ERROR(read_hand(files.hand), "ref.trc", "\"f2\"", "missing in every frame");
}

struct ExampleFiles : HandFiles {
  std::filesystem::path examples;
  explicit ExampleFiles(const std::string& manifest) {
    dir.write("g1.csv", "time,s2,s1\n0,20,10\n0.5,22,12\n1,21,11\n1.5,99,99\n");
    MarkerData markers = reference_markers();
    markers.at(1, 0) = Eigen::Vector3d::Constant(kMissing);  // a1 seen in frame 0 only
    write_trc(dir / "m1.trc", markers);
    examples = dir.write("examples.json", manifest);
  }
};

const char* kExamples = R"({"format": "glovebake-examples/1", "hand": "hand.json", "examples": [
  {"name": "grip", "glove": "g1.csv", "markers": "m1.trc", "glove_window": [0, 1]}]})";

TEST(ReadExamples, ReadsHoldVectorAndMeanMarkers) {
  ExampleFiles files(kExamples);
  HandRig rig = read_hand(files.hand);
  ExampleSet set = read_examples(files.examples, rig);
  EXPECT_EQ(set.hand_path, files.hand);
  ASSERT_EQ(set.examples.size(), 1u);
  const PostureExample& e = set.examples[0];
  EXPECT_EQ(e.name, "grip");
  EXPECT_EQ(e.phi, (std::vector<double>{11.0, 21.0}));  // rig order s1, s2; medians over [0, 1]
  ASSERT_EQ(e.markers_mm.size(), rig.marker_names.size());
  EXPECT_NEAR(e.markers_mm[rig.find_marker("a1")].x(), 0.0, 1e-12);  // only frame 0
  EXPECT_NEAR(e.markers_mm[rig.find_marker("p2")].x(), 40.1, 1e-9);
}

TEST(ReadExamples, MarkerFramesSelectAWindow) {
  ExampleFiles files(replaced(kExamples, "\"glove_window\": [0, 1]", "\"marker_frames\": [2, 2]"));
  HandRig rig = read_hand(files.hand);
  ExampleSet set = read_examples(files.examples, rig);
  // TRC frames are numbered from 1: frame 2 is the second (x = 10 m + 0.2).
  EXPECT_NEAR(set.examples[0].markers_mm[rig.find_marker("p2")].x(), 40.2, 1e-9);
  EXPECT_TRUE(is_missing(set.examples[0].markers_mm[rig.find_marker("a1")]));
}

TEST(ReadExamples, RejectsBadManifests) {
  struct Case {
    std::string from, to;
    std::vector<const char*> expected;
  };
  const std::vector<Case> cases = {
      {"glovebake-examples/1", "glovebake-hand/1", {"/format"}},
      {"\"glove\": \"g1.csv\"", "\"glove\": \"nope.csv\"", {"nope.csv", "cannot open"}},
      {"[0, 1]", "[1, 0]", {"/examples/0/glove_window", "start is after end"}},
      {"[0, 1]", "[5, 6]", {"g1.csv", "column 's1'", "no sample in the window"}},
      {"\"glove_window\": [0, 1]",
       "\"marker_frames\": [0, 1]",
       {"/examples/0/marker_frames", "within 1..2"}},
      {"\"name\": \"grip\"", "\"nom\": \"grip\"", {"/examples/0/nom", "unknown key"}},
      {"\"examples\": [\n", "\"examples\": [], \"x\": [\n", {"/x", "unknown key"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    ExampleFiles files(replaced(kExamples, c.from, c.to));
    HandRig rig = read_hand(files.hand);
    try {
      read_examples(files.examples, rig);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& error) {
      for (const char* fragment : c.expected) {
        EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) << error.what();
      }
    }
  }
}

// Fuzz finding (fuzz_read_examples): "markers": "\u0000es/flat_hand.trc" opened the path cut
// at the NUL, the examples' folder, and read_trc threw std::ios_base::failure reading it
// (libstdc++'s filebuf on EISDIR). A file name with a NUL is refused where it is named; a JSON
// file that cannot be read (a directory) is an InputError.
TEST(ReadExamples, FuzzFileNameWithANulIsRefused) {
  ExampleFiles files(replaced(kExamples, R"("markers": "m1.trc")", R"("markers": "\u0000m1.trc")"));
  HandRig rig = read_hand(files.hand);
  EXPECT_INPUT_ERROR(read_examples(files.examples, rig), "examples.json:/examples/0/markers",
                     "a file name with a NUL byte");
  HandFiles nul(replaced(kHand, R"("reference_markers": "ref.trc")",
                         R"("reference_markers": "ref.trc\u0000x")"));
  EXPECT_INPUT_ERROR(read_hand(nul.hand), "hand.json:/reference_markers", "NUL byte");
  const std::string folder = files.dir.path().string();
  EXPECT_INPUT_ERROR(read_hand(files.dir.path()), folder.c_str(), "is a directory");
}

TEST(ReadExamples, NamesMissingSensorAndMarker) {
  ExampleFiles files(kExamples);
  files.dir.write("g1.csv", "time,s1\n0,1\n");
  HandRig rig = read_hand(files.hand);
  EXPECT_INPUT_ERROR(read_examples(files.examples, rig), "g1.csv", "missing sensor column s2");
  files.dir.write("g1.csv", "time,s1,s2\n0,1,2\n");
  MarkerData markers = reference_markers();
  markers.labels[9] = "renamed";
  write_trc(files.dir / "m1.trc", markers);
  EXPECT_INPUT_ERROR(read_examples(files.examples, rig), "m1.trc", "no marker \"f3\"",
                     "example \"grip\"");
}

// The holds written by a glove's own software (issue 14): the manifest's column map and time
// unit apply to every example's glove file, which may also use ';' and decimal commas.
TEST(ReadExamples, ColumnMapAndTimeUnitApplyToEveryHold) {
  ExampleFiles files(
      replaced(kExamples, R"("hand": "hand.json",)",
               R"("hand": "hand.json", "columns": "cols.json", "time_unit": "ms",)"));
  files.dir.write("cols.json",
                  R"({"format": "glovebake-columns/1", "columns": {"ms": "time", "B": "s2",
                      "A": "s1"}})");
  files.dir.write("g1.csv", "ms;B;A\n0;20;10\n500;22;12\n1000;21,0;11\n1500;99;99\n");
  HandRig rig = read_hand(files.hand);
  const ExampleSet set = read_examples(files.examples, rig);
  EXPECT_EQ(set.examples[0].phi, (std::vector<double>{11.0, 21.0}));  // the window [0, 1] s
  ExampleFiles bad(replaced(kExamples, R"("hand": "hand.json",)",
                            R"("hand": "hand.json", "time_unit": "min",)"));
  EXPECT_INPUT_ERROR(read_examples(bad.examples, read_hand(bad.hand)), "examples.json:/time_unit",
                     "expected \"s\", \"ms\" or \"us\"");
}

}  // namespace
}  // namespace glovebake
