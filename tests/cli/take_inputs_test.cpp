// Glove takes as users have them, end to end (issue 14): the form inspect reports, the column
// map and time unit on every command that reads takes, milliseconds refused, the key rate and
// its jitter, values far outside the examples, and rows taken as postures.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "importers/read_markers.h"
#include "tests/cli/run_glovebake.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::glovebake;
using testing::Invocation;
using testing::TempDir;

// The sample and a model, made once.
class TakeInputsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    rows_ = new std::vector<std::vector<std::string>>;
    const Invocation data = testing::calibrated_sample(dir_->path());
    ASSERT_EQ(data.exit_code, 0) << data.output;
    // The sample take as header and rows of cells.
    std::ifstream in(path("s/takes/fist_to_open.csv"));
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::vector<std::string> cells;
      std::size_t start = 0;
      for (;;) {
        const std::size_t end = line.find(',', start);
        cells.push_back(line.substr(start, end == std::string::npos ? end : end - start));
        if (end == std::string::npos) break;
        start = end + 1;
      }
      rows_->push_back(cells);
    }
  }
  static void TearDownTestSuite() {
    delete rows_;
    delete dir_;
  }
  static std::string path(const std::string& name) { return (dir_->path() / name).string(); }
  static std::string model() { return path("model.json"); }

  // The sample take written with `separator`, each cell passed through `cell(row, column,
  // text)` (row 0 is the header).
  template <typename Cell>
  std::string write(const std::string& name, char separator, Cell&& cell,
                    const std::string& prefix = "") {
    std::string text = prefix;
    for (std::size_t r = 0; r < rows_->size(); ++r) {
      for (std::size_t c = 0; c < (*rows_)[r].size(); ++c)
        text += (c ? std::string(1, separator) : "") + cell(r, c, (*rows_)[r][c]);
      text += "\n";
    }
    return out_.write(name, text).string();
  }
  std::string write_plain(const std::string& name) {
    return write(name, ',', [](std::size_t, std::size_t, const std::string& s) { return s; });
  }

  static TempDir* dir_;
  static std::vector<std::vector<std::string>>* rows_;
  TempDir out_;
};
TempDir* TakeInputsTest::dir_ = nullptr;
std::vector<std::vector<std::string>>* TakeInputsTest::rows_ = nullptr;

bool contains(const Invocation& run, const std::string& text) {
  return run.output.find(text) != std::string::npos;
}

TEST_F(TakeInputsTest, InspectReportsTheFormAndTheRate) {
  // A spreadsheet's export: BOM, ';', quoted header, `Time`, decimal commas.
  const std::string csv = write(
      "excel.csv", ';',
      [](std::size_t r, std::size_t c, std::string s) {
        if (r == 0) return "\"" + std::string(c == 0 ? "Time" : s) + "\"";
        for (char& ch : s) ch = ch == '.' ? ',' : ch;
        return s;
      },
      "\xEF\xBB\xBF");
  const Invocation text = glovebake("inspect " + csv);
  ASSERT_EQ(text.exit_code, 0) << text.output;
  EXPECT_TRUE(contains(text,
                       "form: semicolon separated, UTF-8 byte order mark, quoted header, "
                       "decimal comma, time column 'Time' in s"))
      << text.output;
  EXPECT_TRUE(contains(text, "18 sensors, 480 frames at 120 Hz")) << text.output;
  EXPECT_TRUE(contains(text,
                       "rate: median step 8.33333 ms = 120 Hz, snapped to 120 Hz; step "
                       "jitter "))
      << text.output;
  const Invocation json = glovebake("inspect --json " + csv);
  ASSERT_EQ(json.exit_code, 0) << json.output;
  const auto j = nlohmann::json::parse(json.output);
  EXPECT_EQ(j["separator"], "semicolon");
  EXPECT_EQ(j["bom"], true);
  EXPECT_EQ(j["quoted_header"], true);
  EXPECT_EQ(j["decimal_comma"], true);
  EXPECT_EQ(j["time_column"], "Time");
  EXPECT_EQ(j["rate_hz"], 120.0);
  // Its markers are the plain take's, to the bit.
  const Invocation plain = glovebake("predict " + model() + " " + path("s/takes/fist_to_open.csv") +
                                     " -o " + (out_ / "plain.trc").string());
  const Invocation excel =
      glovebake("predict " + model() + " " + csv + " -o " + (out_ / "excel.trc").string());
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  ASSERT_EQ(excel.exit_code, 0) << excel.output;
  EXPECT_EQ(read_markers(out_ / "plain.trc").positions_mm,
            read_markers(out_ / "excel.trc").positions_mm);
}

TEST_F(TakeInputsTest, NinetyHertzWithFiveDecimalsIsNinetyAndPosturesAreTheRows) {
  char stamp[32];
  const std::string csv =
      write("ninety.csv", ',', [&](std::size_t r, std::size_t c, std::string s) {
        if (r == 0 || c != 0) return s;
        std::snprintf(stamp, sizeof stamp, "%.5f", double(r - 1) / 90.0);
        return std::string(stamp);
      });
  const Invocation inspect = glovebake("inspect " + csv);
  EXPECT_TRUE(contains(inspect, "480 frames at 90 Hz")) << inspect.output;
  EXPECT_TRUE(contains(inspect, "= 90.009 Hz, snapped to 90 Hz")) << inspect.output;
  const Invocation predict =
      glovebake("predict " + model() + " " + csv + " -o " + (out_ / "keys.trc").string());
  ASSERT_EQ(predict.exit_code, 0) << predict.output;
  EXPECT_TRUE(contains(predict, "480 frames at 90 Hz")) << predict.output;
  EXPECT_TRUE(contains(predict,
                       "note: ninety: key rate 90 Hz (median step 11.11 ms = 90.009 Hz, "
                       "snapped to 90 Hz; step jitter "))
      << predict.output;
  const MarkerData keys = read_markers(out_ / "keys.trc");
  EXPECT_EQ(keys.rate_hz, 90.0);

  const Invocation postures = glovebake("predict " + model() + " " + csv + " --as-postures -o " +
                                        (out_ / "rows.trc").string());
  ASSERT_EQ(postures.exit_code, 0) << postures.output;
  EXPECT_TRUE(contains(postures, "480 postures (one per row)")) << postures.output;
  const MarkerData rows = read_markers(out_ / "rows.trc");
  ASSERT_EQ(rows.frame_count(), 480u);
  EXPECT_NEAR(rows.times_s[1], 0.01111, 1e-12);  // the row's own time
  EXPECT_NEAR(rows.times_s[479], 5.32222, 1e-12);
  // The stream stage's options do not apply to rows taken as they are.
  const Invocation bad = glovebake("predict " + model() + " " + csv +
                                   " --as-postures --fps 90 -o " + (out_ / "bad.trc").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_TRUE(contains(bad, "--as-postures takes every row as written: --fps")) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(out_ / "bad.trc"));
}

TEST_F(TakeInputsTest, MillisecondsAreRefusedUntilTheUnitIsGiven) {
  const std::string csv = write("ms.csv", ',', [](std::size_t r, std::size_t c, std::string s) {
    return r == 0 || c != 0 ? s : std::to_string(std::stod(s) * 1000.0);
  });
  const Invocation refused =
      glovebake("bake " + model() + " " + csv + " -o " + (out_ / "ms.glb").string());
  EXPECT_EQ(refused.exit_code, 3) << refused.output;
  EXPECT_TRUE(contains(refused,
                       "ms.csv:line 1, column 'time': time steps of 8.333 (median) read "
                       "as seconds are a 0.12 Hz glove"))
      << refused.output;
  EXPECT_TRUE(contains(refused, "give --time-unit ms")) << refused.output;
  EXPECT_FALSE(std::filesystem::exists(out_ / "ms.glb"));
  const Invocation inspect = glovebake("inspect " + csv);
  EXPECT_EQ(inspect.exit_code, 0) << inspect.output;
  EXPECT_TRUE(contains(inspect, "glovebake: warning: " + csv +
                                    ":line 1, column 'time': the time "
                                    "steps look like ms"))
      << inspect.output;
  const Invocation given =
      glovebake("bake " + model() + " " + csv + " --time-unit ms -o " + (out_ / "ms.glb").string());
  EXPECT_EQ(given.exit_code, 0) << given.output;
  EXPECT_TRUE(contains(given, "480 frames")) << given.output;
  EXPECT_EQ(
      glovebake("bake " + model() + " " + csv + " --time-unit min -o " + (out_ / "x.glb").string())
          .exit_code,
      2);
}

TEST_F(TakeInputsTest, ColumnMapsOnEveryCommandThatReadsTakes) {
  const std::string csv =
      write("theirs.csv", '\t', [](std::size_t r, std::size_t c, std::string s) {
        return r == 0 ? (c == 0 ? "Stamp" : "CH_" + s) : s;
      });
  std::string map = R"({"format": "glovebake-columns/1", "columns": {"Stamp": "time")";
  for (std::size_t c = 1; c < (*rows_)[0].size(); ++c)
    map += ", \"CH_" + (*rows_)[0][c] + "\": \"" + (*rows_)[0][c] + "\"";
  const std::string columns = out_.write("cols.json", map + "}}").string();
  const std::string with = " --columns " + columns;
  const Invocation bake =
      glovebake("bake " + model() + " " + csv + with + " -o " + (out_ / "t.glb").string());
  EXPECT_EQ(bake.exit_code, 0) << bake.output;
  const Invocation predict =
      glovebake("predict " + model() + " " + csv + with + " -o " + (out_ / "t.trc").string());
  EXPECT_EQ(predict.exit_code, 0) << predict.output;
  const Invocation pose = glovebake("pose " + model() + " --frame " + csv + ":10" + with + " -o " +
                                    (out_ / "t.obj").string());
  EXPECT_EQ(pose.exit_code, 0) << pose.output;
  std::filesystem::create_directories(out_ / "takes");
  std::filesystem::copy_file(csv, out_ / "takes/theirs.csv");
  const Invocation batch = glovebake("batch " + model() + " " + (out_ / "takes").string() + with +
                                     " -o " + (out_ / "baked").string() + " -j 1");
  EXPECT_EQ(batch.exit_code, 0) << batch.output;
  const Invocation inspect = glovebake("inspect " + csv + with);
  EXPECT_TRUE(contains(inspect,
                       "tab separated, time column 'Stamp' in s, 19 columns renamed "
                       "('Stamp' read as 'time', 'CH_thumb_roll' read as 'thumb_roll', "))
      << inspect.output;
  // Without it: the sensors the segments need are named, with where to map them.
  const Invocation without =
      glovebake("bake " + model() + " " + csv + " -o " + (out_ / "u.glb").string());
  EXPECT_EQ(without.exit_code, 3) << without.output;
  EXPECT_TRUE(contains(without, "theirs.csv:line 1: header has no 'time' column"))
      << without.output;
  // A bad map: exit 3 naming the map and the pointer.
  const std::string bad = out_.write("bad.json", R"({"format": "glovebake-columns/1"})").string();
  const Invocation refused = glovebake("bake " + model() + " " + csv + " --columns " + bad +
                                       " -o " + (out_ / "v.glb").string());
  EXPECT_EQ(refused.exit_code, 3) << refused.output;
  EXPECT_TRUE(contains(refused, "bad.json:/: missing \"columns\"")) << refused.output;
}

TEST_F(TakeInputsTest, CountsTimesFourIsAWarningThatSaysSo) {
  const std::string csv = write("x4.csv", ',', [](std::size_t r, std::size_t c, std::string s) {
    return r == 0 || c == 0 ? s : std::to_string(std::stod(s) * 4);
  });
  const Invocation bake =
      glovebake("bake " + model() + " " + csv + " -o " + (out_ / "x4.glb").string());
  EXPECT_EQ(bake.exit_code, 0) << bake.output;
  EXPECT_TRUE(contains(bake, "warning: x4: far outside the examples' range in ")) << bake.output;
  EXPECT_TRUE(contains(bake, "scaled or zeroed otherwise")) << bake.output;
  const Invocation sample = glovebake("bake " + model() + " " + path("s/takes/fist_to_open.csv") +
                                      " -o " + (out_ / "s.glb").string());
  EXPECT_TRUE(contains(sample, "note: fist_to_open: slightly outside the examples' range"))
      << sample.output;
  EXPECT_FALSE(contains(sample, "warning: fist_to_open: ")) << sample.output;
}

TEST_F(TakeInputsTest, PoseRepairsItsRowUnlessAsPostures) {
  // A short dropout of the first sensor over rows 100..102 (25 ms): bake fills it, and so
  // does pose; --as-postures takes the row as written and refuses it.
  const std::string csv = write("hole.csv", ',', [](std::size_t r, std::size_t c, std::string s) {
    return c == 1 && r >= 101 && r <= 103 ? std::string() : s;
  });
  const Invocation filled = glovebake("pose " + model() + " --frame " + csv + ":101 -o " +
                                      (out_ / "filled.obj").string());
  EXPECT_EQ(filled.exit_code, 0) << filled.output;
  EXPECT_TRUE(contains(
      filled, "note: " + csv + ":frame 101: sensor '" + (*rows_)[0][1] + "' nan repaired to "))
      << filled.output;
  const Invocation as_written = glovebake("pose " + model() + " --frame " + csv +
                                          ":101 --as-postures -o " + (out_ / "raw.obj").string());
  EXPECT_EQ(as_written.exit_code, 3) << as_written.output;
  EXPECT_TRUE(contains(as_written, csv + ":frame 101: sensor '" + (*rows_)[0][1]))
      << as_written.output;
  EXPECT_TRUE(contains(as_written, "--as-postures takes the row as written")) << as_written.output;
  EXPECT_FALSE(std::filesystem::exists(out_ / "raw.obj"));
}

// Which sensors a model reads is the model's choice: the driving ones and, with the coupled
// method, each segment's coupled sensors. Found in model.json, a missing column of each kind.
TEST_F(TakeInputsTest, MissingColumnsAreFatalOnlyForSensorsTheModelReads) {
  std::ifstream in(model());
  const auto m = nlohmann::json::parse(in);
  std::set<std::string> read;
  std::string coupled, coupled_segment;
  for (const auto& segment : m["hand"]["segments"])
    if (segment.contains("sensor") && segment["sensor"].is_string()) read.insert(segment["sensor"]);
  for (const auto& table : m["tables"]) {
    if (!table.contains("choice") || table["choice"]["method"] != "coupled") continue;
    for (const auto& slot : table["choice"]["coupled_slots"]) {
      const std::string sensor = table["coupled_sensors"][slot.get<std::size_t>()];
      if (read.insert(sensor).second && coupled.empty()) {
        coupled = sensor;
        coupled_segment = table["segment"];
      }
    }
  }
  ASSERT_FALSE(coupled.empty()) << "the sample's auto model has coupled segments";
  // The default model reads all 18 sensors; a kinematic one only the 13 driving sensors.
  const std::string kinematic = (out_ / "kinematic.json").string();
  const Invocation calibrated =
      glovebake("calibrate " + path("s/hand.json") + " " + path("s/examples.json") +
                " --method kinematic -o " + kinematic);
  ASSERT_EQ(calibrated.exit_code, 0) << calibrated.output;
  std::set<std::string> driving;
  for (const auto& segment : m["hand"]["segments"])
    if (segment.contains("sensor") && segment["sensor"].is_string())
      driving.insert(segment["sensor"]);
  std::string unread;
  for (const auto& sensor : m["hand"]["sensors"])
    if (!driving.count(sensor) && unread.empty()) unread = sensor;
  ASSERT_FALSE(unread.empty()) << "a sensor that drives no segment";
  const auto without = [&](const std::string& sensor) {
    const auto& header = (*rows_)[0];
    const std::size_t drop = std::find(header.begin(), header.end(), sensor) - header.begin();
    std::string text;
    for (const auto& row : *rows_) {
      for (std::size_t c = 0, n = 0; c < row.size(); ++c)
        if (c != drop) text += (n++ ? "," : "") + row[c];
      text += "\n";
    }
    return out_.write("no_" + sensor + ".csv", text).string();
  };
  const Invocation fine = glovebake("predict " + kinematic + " " + without(unread) + " -o " +
                                    (out_ / "fine.trc").string());
  EXPECT_EQ(fine.exit_code, 0) << fine.output;
  EXPECT_TRUE(contains(fine, "note: no_" + unread + ": no column for sensor '" + unread +
                                 "', which no segment of the model reads (method kinematic)"))
      << fine.output;
  const Invocation fatal = glovebake("predict " + model() + " " + without(coupled) + " -o " +
                                     (out_ / "fatal.trc").string());
  EXPECT_EQ(fatal.exit_code, 3) << fatal.output;
  EXPECT_TRUE(contains(fatal, "no_" + coupled + ".csv:line 1: no column for sensor '" + coupled +
                                  "' (coupled in segment '" + coupled_segment + "')"))
      << fatal.output;
  EXPECT_FALSE(std::filesystem::exists(out_ / "fatal.trc"));
}

TEST_F(TakeInputsTest, EveryCommandThatReadsTakesListsTheOptions) {
  for (const char* command : {"bake", "batch", "predict", "pose", "inspect"}) {
    const Invocation help = glovebake(std::string(command) + " --help");
    EXPECT_EQ(help.exit_code, 0) << command;
    EXPECT_TRUE(contains(help, "--columns FILE.json")) << command << help.output;
    EXPECT_TRUE(contains(help, "--time-unit s|ms|us")) << command << help.output;
  }
  for (const char* command : {"predict", "pose"})
    EXPECT_TRUE(contains(glovebake(std::string(command) + " --help"), "--as-postures")) << command;
}

}  // namespace
}  // namespace glovebake
