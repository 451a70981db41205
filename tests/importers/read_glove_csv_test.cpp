#include "importers/read_glove_csv.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "importers/write_glove_csv.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::TempDir;

TEST(ReadGloveCsv, ReadsColumnsInAnyOrderWithDropouts) {
  TempDir dir;
  auto file = dir.write("take.csv",
                        "a,time,b\r\n"
                        "1.5,0.0,10\r\n"
                        ",0.01,11\r\n"
                        "2.5,0.02,nan\r\n");
  GloveTake take = read_glove_csv(file);
  EXPECT_EQ(take.name, "take");
  ASSERT_EQ(take.sensors, (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(take.frame_count(), 3u);
  EXPECT_DOUBLE_EQ(take.times_s[2], 0.02);
  EXPECT_DOUBLE_EQ(take.at(0, 0), 1.5);
  EXPECT_TRUE(std::isnan(take.at(1, 0)));
  EXPECT_DOUBLE_EQ(take.at(1, 1), 11.0);
  EXPECT_TRUE(std::isnan(take.at(2, 1)));
}

TEST(ReadGloveCsv, WriteReadRoundTripIsExact) {
  TempDir dir;
  GloveTake take;
  take.sensors = {"s1", "s2"};
  take.times_s = {0.0, 1.0 / 120.0, 2.0 / 120.0};
  take.values = {0.1, 1e-17, 255.0, std::nan(""), -3.25, 1.0 / 3.0};
  write_glove_csv(dir / "t.csv", take);
  GloveTake back = read_glove_csv(dir / "t.csv");
  ASSERT_EQ(back.sensors, take.sensors);
  ASSERT_EQ(back.times_s, take.times_s);
  ASSERT_EQ(back.values.size(), take.values.size());
  for (std::size_t i = 0; i < take.values.size(); ++i) {
    if (std::isnan(take.values[i])) {
      EXPECT_TRUE(std::isnan(back.values[i]));
    } else {
      EXPECT_EQ(back.values[i], take.values[i]) << i;  // bit-exact
    }
  }
}

TEST(ReadGloveCsv, SelectSensorsReordersAndNamesMissingColumns) {
  TempDir dir;
  auto file = dir.write("t.csv", "time,b,a,extra\n0,2,1,9\n");
  GloveTake take = read_glove_csv(file);
  std::vector<std::string> wanted{"a", "b"};
  GloveTake selected = select_sensors(take, wanted, file.string());
  EXPECT_EQ(selected.sensors, wanted);
  EXPECT_EQ(selected.at(0, 0), 1.0);
  EXPECT_EQ(selected.at(0, 1), 2.0);
  std::vector<std::string> more{"a", "c", "d"};
  EXPECT_INPUT_ERROR(select_sensors(take, more, file.string()), "t.csv", "missing sensor columns c, d");
}

TEST(ReadGloveCsv, HoldVectorIsMedianOverWindow) {
  TempDir dir;
  auto file = dir.write("hold.csv", "time,s\n0,100\n1,10\n2,12\n3,\n4,11\n5,500\n");
  GloveTake take = read_glove_csv(file);
  EXPECT_EQ(hold_vector(take, std::make_pair(1.0, 4.0), "hold.csv")[0], 11.0);
  EXPECT_EQ(hold_vector(take, std::nullopt, "hold.csv")[0], 12.0);  // median of 10 11 12 100 500
  EXPECT_EQ(hold_vector(take, std::make_pair(1.0, 2.0), "hold.csv")[0], 11.0);  // even count
  EXPECT_INPUT_ERROR(hold_vector(take, std::make_pair(2.5, 3.5), "hold.csv"), "hold.csv", "column 's'",
                     "no sample in the window");
}

TEST(ReadGloveCsv, RejectsMalformedFiles) {
  TempDir dir;
  EXPECT_INPUT_ERROR(read_glove_csv(dir / "absent.csv"), "absent.csv", "cannot open");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("empty.csv", "")), "empty.csv", "empty file");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("notime.csv", "a,b\n1,2\n")), "notime.csv", "no 'time' column");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("dup.csv", "time,a,a\n0,1,2\n")), "dup.csv", "'a' appears twice");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("hdr.csv", "time,a\n")), "hdr.csv", "no samples");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("count.csv", "time,a\n0,1\n1,2,3\n")), "count.csv:line 3",
                     "expected 2 cells, found 3");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("text.csv", "time,a\n0,1\n1,abc\n")), "text.csv:line 3",
                     "column 'a'", "value \"abc\" is not a number");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("trail.csv", "time,a\n0,1x\n")), "line 2", "\"1x\" is not a number");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("inf.csv", "time,a\n0,inf\n")), "line 2", "\"inf\" is not finite");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("back.csv", "time,a\n0,1\n0.5,1\n0.25,1\n")), "line 4",
                     "goes back");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("tnan.csv", "time,a\n,1\n")), "line 2", "time is empty");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("bin.csv", std::string("\x89PNG\0\0\x1a", 7))), "bin.csv",
                     "binary data");
}

TEST(ReadGloveCsv, AcceptsRepeatedTimestamps) {
  TempDir dir;
  GloveTake take = read_glove_csv(dir.write("rep.csv", "time,a\n0,1\n0,2\n0.01,3\n"));
  EXPECT_EQ(take.frame_count(), 3u);  // resampling (animation/) decides what repeats mean
}

}  // namespace
}  // namespace glovebake
