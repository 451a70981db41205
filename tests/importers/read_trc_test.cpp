#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "core/errors.h"
#include "importers/read_markers.h"
#include "tests/importers/marker_address_limit.h"
#include "tests/test_data.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;

class ReadTrcTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("glovebake-read-trc-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& text, const std::string& name = "in.trc") {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  // Asserts read_trc fails with exactly `place` and a detail containing `detail`.
  void expect_error(const std::string& text, const std::string& place, const std::string& detail) {
    const fs::path path = write(text);
    try {
      read_trc(path);
      ADD_FAILURE() << "no InputError for:\n" << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), path.string());
      EXPECT_EQ(e.place(), place) << e.what();
      EXPECT_NE(e.detail().find(detail), std::string::npos) << e.what();
    }
  }

  // The prefix of every warning about the file write() wrote by default: "<path>:".
  std::string in_trc() const { return (dir_ / "in.trc").string() + ":"; }

  fs::path dir_;
};

// Two markers, three frames, OpenSim's layout (trailing tabs, blank line before the data).
std::string header(const std::string& units = "mm", int frames = 3, int markers = 2) {
  return "PathFileType\t4\t(X/Y/Z)\tsmall.trc\n"
         "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\t"
         "OrigNumFrames\n"
         "50.00\t50.00\t" +
         std::to_string(frames) + "\t" + std::to_string(markers) + "\t" + units +
         "\t50.00\t1\t3\n"
         "Frame#\tTime\tWrist\t\t\tThumbTip\t\t\t\n"
         "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\t\n"
         "\n";
}
const std::string kRows =
    "10\t0.00\t1.5\t-2\t3e2\t4\t5\t6\t\n"
    "11\t0.02\t\t\t\t7\t8\t9\n"
    "12\t0.04\t1\t2\t3\tNaN\tnan\t-nan\t\n";

std::string small(const std::string& units = "mm") { return header(units) + kRows; }

TEST_F(ReadTrcTest, UpperLimbStaticCrlf) {
  const MarkerData data = read_trc(testing::test_data("trc/UpperLimbStatic.trc"));
  ASSERT_EQ(data.marker_count(), 34u);
  ASSERT_EQ(data.frame_count(), 146u);
  EXPECT_EQ(data.rate_hz, 100.0);
  EXPECT_EQ(data.first_frame, 1);
  EXPECT_EQ(data.source_units, "mm");
  EXPECT_EQ(data.labels.front(), "R.Poignee");
  EXPECT_EQ(data.labels[20], "R.Wrist.Ulna");
  EXPECT_EQ(data.labels[21], "R.D5M1");
  EXPECT_EQ(data.labels.back(), "L.D2M1");
  EXPECT_EQ(data.times_s[1], 0.01);
  EXPECT_EQ(data.times_s.back(), 1.45);
  // First row, first marker: -110.70457 -195.27623 728.59015 (exactly as parsed text).
  EXPECT_EQ(data.at(0, 0), Eigen::Vector3d(-110.70457, -195.27623, 728.59015));
  // Last row, last marker (the row ends "607.65802<TAB>1054.88745<TAB>CRLF").
  EXPECT_EQ(data.at(145, 33).z(), 1054.88745);
  EXPECT_EQ(data.at(145, 33).y(), 607.65802);
  for (const Eigen::Vector3d& p : data.positions_mm) EXPECT_FALSE(is_missing(p));
  EXPECT_TRUE(data.warnings.empty()) << data.warnings.front();
}

// Line 14 of UpperLimbStatic.trc carries a 35th, unlabelled trajectory: it is dropped and the
// 34 labelled ones are read in place.
TEST_F(ReadTrcTest, UnlabelledExtraTrajectoriesAreDropped) {
  const MarkerData data = read_trc(testing::test_data("trc/UpperLimbStatic.trc"));
  EXPECT_EQ(data.at(7, 33), Eigen::Vector3d(158.05531, 598.88959, 1063.93286));
  const MarkerData extra =
      read_trc(write(header() + "1\t0\t1\t2\t3\t4\t5\t6\t7\t8\t9\n"
                                "2\t1\t1\t2\t3\t4\t5\t6\n"
                                "3\t2\t1\t2\t3\t4\t5\t6\t\t\t\t10\t11\t12\t\n"));
  EXPECT_EQ(extra.marker_count(), 2u);
  EXPECT_EQ(extra.at(0, 1), Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(extra.at(2, 1), Eigen::Vector3d(4, 5, 6));
  // Extra cells must still be complete triples of numbers.
  expect_error(header() + "1\t0\t1\t2\t3\t4\t5\t6\t7\t8\n", "line 7", "expected 8 cells");
  expect_error(header() + "1\t0\t1\t2\t3\t4\t5\t6\t7\tx\t9\n", "line 7, column 10", "not a number");
}

TEST_F(ReadTrcTest, SmallFileValuesMissingAndFrames) {
  const MarkerData data = read_trc(write(small()));
  ASSERT_EQ(data.labels, (std::vector<std::string>{"Wrist", "ThumbTip"}));
  ASSERT_EQ(data.frame_count(), 3u);
  EXPECT_EQ(data.rate_hz, 50.0);
  EXPECT_EQ(data.first_frame, 10);
  EXPECT_EQ(data.times_s, (std::vector<double>{0.0, 0.02, 0.04}));
  EXPECT_EQ(data.at(0, 0), Eigen::Vector3d(1.5, -2, 300));
  EXPECT_EQ(data.at(0, 1), Eigen::Vector3d(4, 5, 6));
  EXPECT_TRUE(data.at(1, 0).array().isNaN().all()) << "three empty cells are a missing marker";
  EXPECT_EQ(data.at(1, 1), Eigen::Vector3d(7, 8, 9));
  EXPECT_TRUE(data.at(2, 1).array().isNaN().all()) << "three NaN cells (OpenSim) are missing";
  EXPECT_TRUE(data.warnings.empty())
      << "one trailing tab is the usual form: " << data.warnings.front();
}

TEST_F(ReadTrcTest, UnitsAreConvertedToMillimetres) {
  const MarkerData metres = read_trc(write(small("m")));
  EXPECT_EQ(metres.source_units, "m");
  EXPECT_EQ(metres.at(0, 0), Eigen::Vector3d(1500, -2000, 300000));
  const MarkerData centimetres = read_trc(write(small("cm")));
  EXPECT_EQ(centimetres.source_units, "cm");
  EXPECT_EQ(centimetres.at(1, 1), Eigen::Vector3d(70, 80, 90));
  EXPECT_TRUE(is_missing(centimetres.at(1, 0)));
  expect_error(small("inch"), "line 3, column 5", "unknown Units \"inch\"");
}

TEST_F(ReadTrcTest, CrlfAndLfReadTheSame) {
  std::string crlf;
  for (char c : small()) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const MarkerData a = read_trc(write(small(), "lf.trc"));
  const MarkerData b = read_trc(write(crlf, "crlf.trc"));
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.times_s, b.times_s);
  for (std::size_t i = 0; i < a.positions_mm.size(); ++i) {
    EXPECT_TRUE(a.positions_mm[i] == b.positions_mm[i] ||
                (is_missing(a.positions_mm[i]) && is_missing(b.positions_mm[i])));
  }
  // Trailing blank lines are fine; a blank line inside the data is not.
  EXPECT_EQ(read_trc(write(small() + "\n\r\n")).frame_count(), 3u);
  expect_error(header() + "10\t0\t1\t2\t3\t4\t5\t6\n\n11\t1\t1\t2\t3\t4\t5\t6\n", "line 8",
               "blank line inside the data");
}

TEST_F(ReadTrcTest, MalformedHeaders) {
  expect_error("", "line 1", "file ends inside the TRC header");
  expect_error("PathFileType\t4\n", "line 2", "file ends inside the TRC header");
  expect_error("Frame#\tTime\n" + kRows, "line 1, column 1", "expected \"PathFileType\"");
  expect_error(
      "PathFileType 4 (X/Y/Z) a.trc\n"
      "DataRate CameraRate NumFrames NumMarkers Units\n"
      "50 50 3 2 mm\n",
      "line 1, column 1", "expected \"PathFileType\"");
  expect_error(
      "PathFileType\t4\n"
      "DataRate CameraRate NumFrames NumMarkers Units\n"
      "50 50 3 2 mm\n",
      "line 2", "not tab separated");
  std::string no_markers = small();
  no_markers.replace(no_markers.find("NumMarkers"), 10, "NumMarkerz");
  expect_error(no_markers, "line 2", "no NumMarkers");
  std::string no_value = small();
  no_value.replace(no_value.find("\t3\t2\t"), 5, "\t\t2\t");
  expect_error(no_value, "line 3, column 3", "no value for NumFrames");
  expect_error(header("mm", 3, 3) + kRows, "line 4, column 9",
               "NumMarkers is 3 but only 2 marker labels");
  expect_error(header("mm", 3, 1) + kRows, "line 4, column 6", "beyond NumMarkers 1");
  expect_error(header("mm", 0) + kRows, "line 3, column 3", "NumFrames must be at least 1");
  expect_error(header("mm", 3, -2) + kRows, "line 3, column 4", "NumMarkers must be at least 1");
  expect_error(header("mm", 1000000000) + kRows, "line 3", "do not fit in the file");
  // 30 rows would fit as lines, but not with 20 markers' cells each (61 bytes at least).
  expect_error(header("mm", 30, 20) + std::string(60, '\n'), "line 3",
               "NumFrames 30 / NumMarkers 20 do not fit in the file (271 bytes; each row takes "
               "at least 3 × NumMarkers + 1)");
  std::string bad_count = small();
  bad_count.replace(bad_count.find("\t3\t2\t"), 5, "\t3x\t2\t");
  expect_error(bad_count, "line 3, column 3", "NumFrames \"3x\" is not an integer");
  std::string bad_rate = small();
  bad_rate.replace(bad_rate.find("50.00"), 5, "fast");
  expect_error(bad_rate, "line 3, column 1", "DataRate \"fast\" is not a number");
  std::string spacer = small();
  spacer.replace(spacer.find("Wrist\t\t\t"), 8, "Wrist\tx\t\t");
  expect_error(spacer, "line 4, column 4", "expected an empty cell after label \"Wrist\"");
  std::string duplicate = small();
  duplicate.replace(duplicate.find("ThumbTip"), 8, "Wrist");
  expect_error(duplicate, "line 4, column 6", "duplicate marker label \"Wrist\"");
  std::string frame_col = small();
  frame_col.replace(frame_col.find("Frame#"), 6, "Frame");
  expect_error(frame_col, "line 4, column 1", "\"Frame#\" and \"Time\"");
  std::string xyz = small();
  xyz.replace(xyz.find("Y2"), 2, "Q2");
  expect_error(xyz, "line 5, column 7", "expected column name Y2, found \"Q2\"");
}

TEST_F(ReadTrcTest, MalformedRows) {
  expect_error(header() + "10\t0\t1\t2\t3\t4\t5\n", "line 7", "expected 8 cells");
  expect_error(header() + "10\t0\t1\t2\t3\t4\t5\t6\n11\t0.1\t1\t2\t3\t4\t5\n", "line 8",
               "expected 8 cells");
  expect_error(header() + "10\t0\t1\t2\tabc\t4\t5\t6\n", "line 7, column 5",
               "coordinate \"abc\" is not a number");
  expect_error(header() + "10\t0\t1\t2\t3.5mm\t4\t5\t6\n", "line 7, column 5",
               "coordinate \"3.5mm\" is not a number");
  expect_error(header() + "10\t0\t1\t2\t3\t4\t5\tinf\n", "line 7, column 8", "is not finite");
  expect_error(header() + "10\t0\t1\t2\t3\t-Infinity\t5\t6\n", "line 7, column 6", "is not finite");
  expect_error(header() + "10\t0\t1\t2\t3\t4\t1e999\t6\n", "line 7, column 7", "out of range");
  expect_error(header() + "10\t0\t1\t\t3\t4\t5\t6\n", "line 7, column 3",
               "some coordinates missing and some present");
  expect_error(header() + "10\t0\t1\t2\t3\tnan\t5\t6\n", "line 7, column 6",
               "some coordinates missing and some present");
  expect_error(header() + "10\t\t1\t2\t3\t4\t5\t6\n", "line 7, column 2", "Time is empty");
  expect_error(header() + "10\tnan\t1\t2\t3\t4\t5\t6\n", "line 7, column 2", "not finite");
  expect_error(header() + "1.5\t0\t1\t2\t3\t4\t5\t6\n", "line 7, column 1", "not an integer");
  expect_error(header() + "10\t0.1\t1\t2\t3\t4\t5\t6\n11\t0.1\t1\t2\t3\t4\t5\t6\n",
               "line 8, column 2", "Time does not increase");
  expect_error(header() + "10\t0\t1\t2\t3\t4\t5\t6\n", "line 8", "NumFrames is 3 but 1 data rows");
  expect_error(header("mm", 2) + kRows, "line 9", "more data rows than NumFrames 2");
}

// ---- Irregular files real systems write: read, with a warning
// ------------------------------------

TEST_F(ReadTrcTest, MissingUnitsIsMillimetres) {
  // The Units value left empty, the column gone from both lines, or the value line ending early.
  std::string empty_value = small();
  empty_value.replace(empty_value.find("\tmm\t"), 4, "\t\t");
  std::string no_column = small();
  no_column.replace(no_column.find("\tUnits"), 6, "");
  no_column.replace(no_column.find("\tmm\t"), 4, "\t");
  const std::string short_values =
      "PathFileType\t4\t(X/Y/Z)\tsmall.trc\n"
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
      "50.00\t50.00\t3\t2\n" +
      header().substr(header().find("Frame#")) + kRows;
  const MarkerData reference = read_trc(write(small(), "reference.trc"));
  for (const auto& [text, warning] :
       {std::pair{empty_value, "line 3, column 5: no value for Units; millimetres assumed"},
        std::pair{no_column, "line 2: header has no Units; millimetres assumed"},
        std::pair{short_values, "line 3, column 5: no value for Units; millimetres assumed"}}) {
    SCOPED_TRACE(warning);
    const MarkerData data = read_trc(write(text));
    EXPECT_EQ(data.source_units, "mm");
    EXPECT_EQ(data.labels, reference.labels);
    EXPECT_EQ(data.times_s, reference.times_s);
    EXPECT_EQ(data.at(0, 0), Eigen::Vector3d(1.5, -2, 300));
    EXPECT_EQ(data.at(1, 1), Eigen::Vector3d(7, 8, 9));
    EXPECT_TRUE(is_missing(data.at(1, 0)));
    EXPECT_EQ(data.warnings, std::vector<std::string>{in_trc() + warning});
  }
}

TEST_F(ReadTrcTest, TrailingTabsAreIgnored) {
  // Rows 7 and 9 end in two tabs (row 8 in the usual one); the header lines carry extra ones.
  std::string text = header() +
                     "10\t0.00\t1.5\t-2\t3e2\t4\t5\t6\t\t\n"
                     "11\t0.02\t\t\t\t7\t8\t9\t\n"
                     "12\t0.04\t1\t2\t3\t\t\t\t\t\n";
  text.replace(text.find("small.trc\n"), 10, "small.trc\t\t\n");
  text.replace(text.find("OrigNumFrames\n"), 14, "OrigNumFrames\t\t\n");
  text.replace(text.find("\t1\t3\n"), 5, "\t1\t3\t\t\n");
  const MarkerData data = read_trc(write(text));
  ASSERT_EQ(data.frame_count(), 3u);
  EXPECT_EQ(data.times_s, (std::vector<double>{0.0, 0.02, 0.04}));
  EXPECT_EQ(data.at(0, 0), Eigen::Vector3d(1.5, -2, 300));
  EXPECT_EQ(data.at(0, 1), Eigen::Vector3d(4, 5, 6));
  EXPECT_TRUE(is_missing(data.at(1, 0)));
  EXPECT_EQ(data.at(1, 1), Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(data.at(2, 0), Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(is_missing(data.at(2, 1))) << "the row's last three cells before its tabs are empty";
  EXPECT_EQ(data.warnings, std::vector<std::string>{
                               in_trc() + "line 7: 2 tabs at the end of the line ignored (and on "
                                          "1 more line)"});
  // One row only: no "more lines"; a cell before the tabs that is not empty is still an error.
  EXPECT_EQ(read_trc(write(header("mm", 1) + "10\t0\t1\t2\t3\t4\t5\t6\t\t\n")).warnings,
            std::vector<std::string>{in_trc() + "line 7: 2 tabs at the end of the line ignored"});
  expect_error(header("mm", 1) + "10\t0\t1\t2\t3\t4\t5\t6\t7\t\n", "line 7", "expected 8 cells");
}

TEST_F(ReadTrcTest, FrameNumberGapsKeepTheRowsAtTheirTimes) {
  // Frames 10, 11, then 14 (12 and 13 dropped by the exporter), 15, then 20.
  const std::string rows =
      "10\t0.00\t1\t2\t3\t4\t5\t6\n"
      "11\t0.02\t1\t2\t3\t4\t5\t6\n"
      "14\t0.08\t7\t8\t9\t4\t5\t6\n"
      "15\t0.10\t1\t2\t3\t4\t5\t6\n"
      "20\t0.20\t1\t2\t3\t\t\t\n";
  const MarkerData data = read_trc(write(header("mm", 5) + rows));
  ASSERT_EQ(data.frame_count(), 5u);
  EXPECT_EQ(data.first_frame, 10);
  EXPECT_EQ(data.times_s, (std::vector<double>{0.0, 0.02, 0.08, 0.10, 0.20}));
  EXPECT_EQ(data.at(2, 0), Eigen::Vector3d(7, 8, 9));
  EXPECT_TRUE(is_missing(data.at(4, 1)));
  EXPECT_EQ(data.warnings,
            std::vector<std::string>{in_trc() +
                                     "line 9, column 1: Frame# 14 follows 11 (Frame# is not "
                                     "consecutive at 2 rows); every row is kept as a frame at its "
                                     "Time, no frames are inserted"});
  // A single gap names no count.
  const MarkerData one = read_trc(write(header("mm", 2) + "1\t0\t1\t2\t3\t4\t5\t6\n"
                                                          "3\t0.02\t1\t2\t3\t4\t5\t6\n"));
  EXPECT_EQ(one.warnings, std::vector<std::string>{
                              in_trc() + "line 8, column 1: Frame# 3 follows 1; every row is kept "
                                         "as a frame at its Time, no frames are inserted"});
}

// A header claiming billions of frames and markers is refused from the file's real size before
// anything is allocated: under a 1 GiB address-space limit the reader ends in its InputError.
TEST_F(ReadTrcTest, HugeClaimedCountsAreRefusedUnderAnAddressSpaceLimit) {
  if (testing::kAddressSanitizer) GTEST_SKIP() << "AddressSanitizer needs the address space";
  ASSERT_TRUE(testing::address_limit_works()) << "2 GiB allocated under the limit";
  for (const auto& [frames, markers] :
       {std::pair{2000000000, 2}, std::pair{3, 2000000000}, std::pair{2000000000, 2000000000}}) {
    const fs::path path = write(header("mm", frames, markers) + kRows);
    const testing::LimitedRun run = testing::run_with_address_limit([&] { read_trc(path); });
    EXPECT_EQ(run.outcome, testing::LimitedRun::Outcome::kInputError) << run.message;
    EXPECT_EQ(run.message.rfind(path.string() + ":line 3: NumFrames " + std::to_string(frames) +
                                    " / NumMarkers " + std::to_string(markers) +
                                    " do not fit in the file",
                                0),
              0u)
        << run.message;
  }
  EXPECT_EQ(testing::run_with_address_limit([&] { read_trc(write(small())); }).outcome,
            testing::LimitedRun::Outcome::kReturned);
}

TEST_F(ReadTrcTest, BinaryGarbageIsAnInputError) {
  std::mt19937 random(1234);
  std::string garbage(4096, '\0');
  for (char& c : garbage) c = static_cast<char>(random());
  expect_error(garbage, "line 1, column 1", "not a TRC file");
  // Any mutation of a valid file either reads or throws InputError: never crashes or hangs.
  const std::string valid = small();
  for (int trial = 0; trial < 500; ++trial) {
    std::string text = valid;
    const int edits = 1 + trial % 4;
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = random() % text.size();
      switch (random() % 3) {
        case 0:
          text[at] = static_cast<char>(random());
          break;
        case 1:
          text.erase(at, 1 + random() % 8);
          break;
        default:
          text.insert(at, 1, "\t\n\r0.-e "[random() % 8]);
          break;
      }
      if (text.empty()) text = "x";
    }
    const fs::path path = write(text, "mutated.trc");
    try {
      read_trc(path);
    } catch (const InputError&) {
    }
  }
}

TEST_F(ReadTrcTest, MissingFileIsAnInputError) {
  EXPECT_THROW(read_trc(dir_ / "absent.trc"), InputError);
}

}  // namespace
}  // namespace glovebake

namespace glovebake {
namespace {

// As the marker CSV (its fuzz finding): the file's unit applied, beyond ±1e9 mm is refused.
TEST_F(ReadTrcTest, CoordinatesBeyondAThousandKilometresAreRefused) {
  expect_error(header("m", 1) + "1\t0\t1\t2\t3\t4\t5e300\t6\t\n", "line 7, column 7",
               "coordinate 5e300 is beyond ±1e9 mm");
}

}  // namespace
}  // namespace glovebake
