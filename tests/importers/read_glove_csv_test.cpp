#include "importers/read_glove_csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "core/errors.h"
#include "exporter/write_glove_csv.h"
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
  EXPECT_INPUT_ERROR(select_sensors(take, more, file.string()), "t.csv",
                     "missing sensor columns c, d");
}

TEST(ReadGloveCsv, HoldVectorIsMedianOverWindow) {
  TempDir dir;
  auto file = dir.write("hold.csv", "time,s\n0,100\n1,10\n2,12\n3,\n4,11\n5,500\n");
  GloveTake take = read_glove_csv(file);
  EXPECT_EQ(hold_vector(take, std::make_pair(1.0, 4.0), "hold.csv")[0], 11.0);
  EXPECT_EQ(hold_vector(take, std::nullopt, "hold.csv")[0], 12.0);  // median of 10 11 12 100 500
  EXPECT_EQ(hold_vector(take, std::make_pair(1.0, 2.0), "hold.csv")[0], 11.0);  // even count
  EXPECT_INPUT_ERROR(hold_vector(take, std::make_pair(2.5, 3.5), "hold.csv"), "hold.csv",
                     "column 's'", "no sample in the window");
}

TEST(ReadGloveCsv, RejectsMalformedFiles) {
  TempDir dir;
  EXPECT_INPUT_ERROR(read_glove_csv(dir / "absent.csv"), "absent.csv", "cannot open");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("empty.csv", "")), "empty.csv", "empty file");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("notime.csv", "a,b\n1,2\n")), "notime.csv",
                     "no 'time' column");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("dup.csv", "time,a,a\n0,1,2\n")), "dup.csv",
                     "'a' appears twice");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("hdr.csv", "time,a\n")), "hdr.csv", "no samples");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("count.csv", "time,a\n0,1\n1,2,3\n")),
                     "count.csv:line 3", "expected 2 cells, found 3");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("text.csv", "time,a\n0,1\n1,abc\n")),
                     "text.csv:line 3", "column 'a'", "value \"abc\" is not a number");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("trail.csv", "time,a\n0,1x\n")), "line 2",
                     "\"1x\" is not a number");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("inf.csv", "time,a\n0,inf\n")), "line 2",
                     "\"inf\" is not finite");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("back.csv", "time,a\n0,1\n0.5,1\n0.25,1\n")),
                     "line 4", "goes back");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("tnan.csv", "time,a\n,1\n")), "line 2",
                     "time is empty");
  EXPECT_INPUT_ERROR(read_glove_csv(dir.write("bin.csv", std::string("\x89PNG\0\0\x1a", 7))),
                     "bin.csv", "binary data");
}

TEST(ReadGloveCsv, AcceptsRepeatedTimestamps) {
  TempDir dir;
  GloveTake take = read_glove_csv(dir.write("rep.csv", "time,a\n0,1\n0,2\n0.01,3\n"));
  EXPECT_EQ(take.frame_count(), 3u);  // resampling (animation/) decides what repeats mean
}

// A long take of fixed-width lines (so where the parallel reader cuts it is known): line i of
// the body (0-based) is at byte i · kLine after the header.
constexpr std::size_t kLine = 26;           // "0000.008333,012.50,100.25\n"
constexpr std::size_t kBodyLines = 160000;  // 4.2 MB: three runs of lines on three threads
const std::string kHeader = "time,a,b\n";

std::vector<std::string> long_take_lines() {
  std::vector<std::string> lines(kBodyLines);
  char buffer[64];
  for (std::size_t i = 0; i < kBodyLines; ++i) {
    std::snprintf(buffer, sizeof buffer, "%011.6f,%06.2f,%06.2f\n", double(i) / 120.0,
                  double(i % 700) / 7.0, double(i % 300) / 3.0);
    lines[i] = buffer;
  }
  return lines;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string text = kHeader;
  for (const std::string& line : lines) text += line;
  return text;
}

// The body line where run r + 1 of `runs` starts (the reader cuts at the first '\n' at or after
// an even share of the body's bytes).
std::size_t run_start(std::size_t r, std::size_t runs) {
  return kBodyLines * kLine * (r + 1) / runs / kLine + 1;
}

// read_glove_csv on one and on three threads: the same take, or the same error.
void expect_same_on_threads(const std::filesystem::path& file, const std::string& what) {
  std::string one_error, three_error;
  GloveTake one, three;
  try {
    one = read_glove_csv(file, 1);
  } catch (const InputError& e) {
    one_error = e.what();
  }
  try {
    three = read_glove_csv(file, 3);
  } catch (const InputError& e) {
    three_error = e.what();
  }
  EXPECT_EQ(three_error, one_error) << what;
  EXPECT_EQ(three.sensors, one.sensors) << what;
  EXPECT_EQ(three.times_s, one.times_s) << what;
  ASSERT_EQ(three.values.size(), one.values.size()) << what;
  for (std::size_t i = 0; i < one.values.size(); ++i) {
    ASSERT_TRUE(three.values[i] == one.values[i] ||
                (std::isnan(three.values[i]) && std::isnan(one.values[i])))
        << what << ": value " << i;
  }
}

TEST(ReadGloveCsv, LongFileOnThreadsIsTheSameTake) {
  TempDir dir;
  std::vector<std::string> lines = long_take_lines();
  ASSERT_EQ(lines[0].size(), kLine);
  // Comments, blank lines, CRLF and dropouts, also at the runs' first lines.
  for (std::size_t r = 0; r < 2; ++r) {
    const std::size_t at = run_start(r, 3);
    lines[at] = "# comment at a cut " + std::string(kLine - 20, '-') + "\n";
    lines[at + 1] = std::string(kLine - 1, ' ') + "\n";
    lines[at + 2].replace(19, 6, "      ");  // an empty b cell: a dropout
  }
  for (std::size_t i = 5; i < kBodyLines; i += 9973)
    lines[i].replace(kLine - 2, 1, "\r");  // "…100.2\r\n"
  const auto file = dir.write("long.csv", joined(lines));
  const GloveTake take = read_glove_csv(file, 3);
  EXPECT_EQ(take.frame_count(), kBodyLines - 4);
  EXPECT_TRUE(std::isnan(take.at(run_start(0, 3), 1)));  // body line at + 2 is frame at
  expect_same_on_threads(file, "clean");
}

TEST(ReadGloveCsv, LongFileOnThreadsReportsTheFirstErrorAsOneThreadDoes) {
  TempDir dir;
  const std::vector<std::string> clean = long_take_lines();
  const std::size_t cut = run_start(0, 3);
  const std::size_t second_cut = run_start(1, 3);
  auto back_in_time = [](std::string& line) { line.replace(0, 11, "0000.000000"); };
  struct Defect {
    const char* what;
    std::function<void(std::vector<std::string>&)> apply;
  };
  const std::vector<Defect> defects = {
      {"time goes back on a run's first line", [&](auto& l) { back_in_time(l[cut]); }},
      {"time goes back on the line before a cut", [&](auto& l) { back_in_time(l[cut - 1]); }},
      {"time goes back after a comment at a cut",
       [&](auto& l) {
         l[cut] = "#" + std::string(kLine - 2, 'x') + "\n";
         back_in_time(l[cut + 1]);
       }},
      {"time goes back at a cut, a bad cell later in that run",
       [&](auto& l) {
         back_in_time(l[cut]);
         l[cut + 50].replace(12, 6, "abcdef");
       }},
      {"a bad time cell on a run's first line",
       [&](auto& l) { l[cut].replace(0, 11, "0000.00000x"); }},
      {"a bad time cell and time going back on one line at a cut",
       [&](auto& l) { l[cut].replace(0, 11, "-000.00000x"); }},
      {"cell count in the third run, a bad value in the second",
       [&](auto& l) {
         l[second_cut + 10].insert(kLine - 1, ",7");
         l[cut + 10].replace(12, 6, "12.5.5");
       }},
      {"cell count in the third run only",
       [&](auto& l) { l[second_cut + 10].insert(kLine - 1, ",7"); }},
      {"infinity at the very end", [&](auto& l) { l.back().replace(12, 6, "inf   "); }},
  };
  for (const Defect& defect : defects) {
    std::vector<std::string> lines = clean;
    defect.apply(lines);
    expect_same_on_threads(dir.write("bad.csv", joined(lines)), defect.what);
  }
}

// A directory opened, and seeking to its end gave a size of 2^63 - 1: std::bad_alloc. (Found
// trying every reader on a directory after fuzz_read_examples found read_trc throwing on one.)
TEST(ReadGloveCsv, DirectoryIsAnInputError) {
  TempDir dir;
  std::filesystem::create_directories(dir / "take.csv");
  EXPECT_INPUT_ERROR(read_glove_csv(dir / "take.csv"), "take.csv", "not a regular file");
}

}  // namespace
}  // namespace glovebake
