#include "exporter/write_markers.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>

#include "core/errors.h"
#include "importers/read_markers.h"
#include "tests/test_data.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;

class WriteMarkersTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("glovebake-write-markers-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Values chosen to need all 17 significant digits, or to be awkward for text round trips (up to
// the ±1e9 mm the readers take).
MarkerData awkward_data() {
  MarkerData data;
  data.labels = {"A", "B.second", "C 3"};
  data.rate_hz = 119.88011988011988;
  data.first_frame = 37;
  const double values[] = {1.0 / 3.0,          -0.0,    1e-300,
                           123456789.12345678, -2.5e-7, 0.1,
                           234567890.12345678, -1e-5,   std::nextafter(1.0, 2.0)};
  for (int f = 0; f < 4; ++f) {
    data.times_s.push_back(f / data.rate_hz + 0.1);
    for (int m = 0; m < 3; ++m) {
      if (f == 2 && m == 1) {
        data.positions_mm.push_back(Eigen::Vector3d::Constant(kMissing));
        continue;
      }
      const int i = (f * 3 + m) % 7;
      data.positions_mm.emplace_back(values[i], values[i + 1] * (f + 1), values[i + 2] - m);
    }
  }
  return data;
}

// Bitwise equality (so -0.0 and NaN positions are checked too).
void expect_same_samples(const MarkerData& a, const MarkerData& b) {
  ASSERT_EQ(a.labels, b.labels);
  ASSERT_EQ(a.frame_count(), b.frame_count());
  ASSERT_EQ(a.positions_mm.size(), b.positions_mm.size());
  for (std::size_t f = 0; f < a.frame_count(); ++f) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a.times_s[f]),
              std::bit_cast<std::uint64_t>(b.times_s[f]))
        << "frame " << f;
  }
  for (std::size_t i = 0; i < a.positions_mm.size(); ++i) {
    EXPECT_EQ(is_missing(a.positions_mm[i]), is_missing(b.positions_mm[i])) << "sample " << i;
    if (is_missing(a.positions_mm[i])) continue;
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(a.positions_mm[i][k]),
                std::bit_cast<std::uint64_t>(b.positions_mm[i][k]))
          << "sample " << i << " axis " << k << ": " << a.positions_mm[i][k] << " vs "
          << b.positions_mm[i][k];
    }
  }
}

TEST_F(WriteMarkersTest, TrcRoundTripIsBitExact) {
  const MarkerData data = awkward_data();
  write_trc(dir_ / "out.trc", data);
  const MarkerData back = read_trc(dir_ / "out.trc");
  expect_same_samples(data, back);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(back.rate_hz), std::bit_cast<std::uint64_t>(data.rate_hz));
  EXPECT_EQ(back.first_frame, 37);
  EXPECT_EQ(back.source_units, "mm");
}

TEST_F(WriteMarkersTest, CsvRoundTripIsBitExact) {
  const MarkerData data = awkward_data();
  write_marker_csv(dir_ / "out.csv", data);
  const std::string text = slurp(dir_ / "out.csv");
  EXPECT_TRUE(text.starts_with("# units: mm\ntime,A_x,A_y,A_z,B.second_x,")) << text;
  const MarkerData back = read_marker_csv(dir_ / "out.csv");
  expect_same_samples(data, back);
  // CSV carries no rate: it is derived from the (uniform) time steps.
  EXPECT_NEAR(back.rate_hz, data.rate_hz, 1e-6);
}

TEST_F(WriteMarkersTest, TrcHeaderIsOpenSimShaped) {
  MarkerData data;
  data.labels = {"M1", "M2"};
  data.rate_hz = 100;
  data.times_s = {0.0, 0.01};
  data.positions_mm = {{1, 2, 3}, Eigen::Vector3d::Constant(kMissing), {4, 5, 6}, {7, 8, 9}};
  write_trc(dir_ / "shape.trc", data);
  EXPECT_EQ(slurp(dir_ / "shape.trc"),
            "PathFileType\t4\t(X/Y/Z)\tshape.trc\n"
            "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
            "OrigDataStartFrame\tOrigNumFrames\n"
            "100\t100\t2\t2\tmm\t100\t1\t2\n"
            "Frame#\tTime\tM1\t\t\tM2\t\t\n"
            "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
            "\n"
            "1\t0\t1\t2\t3\t\t\t\n"
            "2\t0.01\t4\t5\t6\t7\t8\t9\n");
}

// Real data through the writer: TRC (CRLF, extra unlabelled columns) and C3D in metres with
// NaN gaps both come back identical after TRC and CSV.
TEST_F(WriteMarkersTest, RealFilesRoundTrip) {
  for (const fs::path& source : {testing::test_data("trc/UpperLimbStatic.trc"),
                                 testing::test_data("c3d/kinematics_racing_static.c3d"),
                                 testing::test_data("c3d/Eb015pi.c3d")}) {
    SCOPED_TRACE(source.string());
    const MarkerData data = read_markers(source);
    write_markers(dir_ / "copy.trc", data);
    const MarkerData trc = read_markers(dir_ / "copy.trc");
    expect_same_samples(data, trc);
    EXPECT_EQ(trc.rate_hz, data.rate_hz);
    EXPECT_EQ(trc.first_frame, data.first_frame);
    write_markers(dir_ / "copy.csv", data);
    expect_same_samples(data, read_markers(dir_ / "copy.csv"));
  }
}

TEST_F(WriteMarkersTest, DispatchIsCaseInsensitiveAndRejectsUnknown) {
  const MarkerData data = awkward_data();
  write_markers(dir_ / "UPPER.TRC", data);
  EXPECT_TRUE(slurp(dir_ / "UPPER.TRC").starts_with("PathFileType\t4"));
  write_markers(dir_ / "Mixed.Csv", data);
  EXPECT_TRUE(slurp(dir_ / "Mixed.Csv").starts_with("# units: mm\n"));
  EXPECT_THROW(write_markers(dir_ / "out.c3d", data), OutputError);
  EXPECT_THROW(write_markers(dir_ / "noext", data), OutputError);
  EXPECT_FALSE(fs::exists(dir_ / "out.c3d"));
}

TEST_F(WriteMarkersTest, UnwritableLabelsFailAndLeaveNothing) {
  MarkerData data = awkward_data();
  data.labels[1] = "tab\there";
  EXPECT_THROW(write_trc(dir_ / "bad.trc", data), OutputError);
  data.labels[1] = "comma,here";
  EXPECT_THROW(write_marker_csv(dir_ / "bad.csv", data), OutputError);
  data.labels[1] = "";
  EXPECT_THROW(write_trc(dir_ / "bad.trc", data), OutputError);
  EXPECT_TRUE(fs::is_empty(dir_)) << "no partial or temporary file may be left";
}

TEST_F(WriteMarkersTest, MissingFolderIsAnOutputError) {
  EXPECT_THROW(write_trc(dir_ / "no/such/dir/out.trc", awkward_data()), OutputError);
  EXPECT_THROW(write_marker_csv(dir_ / "no/such/dir/out.csv", awkward_data()), OutputError);
}

TEST_F(WriteMarkersTest, OverwritesAtomically) {
  write_trc(dir_ / "out.trc", awkward_data());
  MarkerData other = awkward_data();
  other.labels = {"X", "Y", "Z"};
  write_trc(dir_ / "out.trc", other);
  EXPECT_EQ(read_trc(dir_ / "out.trc").labels, other.labels);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

}  // namespace
}  // namespace glovebake
