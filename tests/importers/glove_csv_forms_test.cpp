// Glove CSVs as spreadsheets and glove software write them (issue 14): a byte order mark,
// quoted headers, ';' or tab separators, decimal commas, `Time`, the glove's own channel names
// through a column map, and times in milliseconds — each read as the plain form, or refused
// with a message that names the real problem.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/errors.h"
#include "importers/read_glove_csv.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::TempDir;

// The plain form every variant below must read as.
const std::string kPlain = "time,a,b\n0,1.5,10\n0.01,2.5,11\n0.02,3.5,12\n";

void expect_plain(const GloveTake& take) {
  ASSERT_EQ(take.sensors, (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(take.times_s, (std::vector<double>{0, 0.01, 0.02}));
  EXPECT_EQ(take.values, (std::vector<double>{1.5, 2.5, 3.5, 10, 11, 12}));
}

GloveTake read(const std::filesystem::path& file, GloveCsvForm* form = nullptr,
               const ColumnMap& columns = {}) {
  GloveCsvOptions options;
  options.columns = columns;
  return read_glove_csv(file, options, form);
}

TEST(GloveCsvForms, PlainCommaFileIsDetectedAsSuch) {
  TempDir dir;
  GloveCsvForm form;
  expect_plain(read(dir.write("t.csv", kPlain), &form));
  EXPECT_EQ(form.separator, ',');
  EXPECT_FALSE(form.bom);
  EXPECT_FALSE(form.quoted);
  EXPECT_FALSE(form.decimal_comma);
  EXPECT_EQ(form.time_column, "time");
  EXPECT_EQ(form.header_line, 1u);
}

TEST(GloveCsvForms, ByteOrderMarkIsSkippedAndReported) {
  TempDir dir;
  GloveCsvForm form;
  expect_plain(read(dir.write("bom.csv", "\xEF\xBB\xBF" + kPlain), &form));
  EXPECT_TRUE(form.bom);
  EXPECT_INPUT_ERROR(read(dir.write("u16.csv", std::string("\xFF\xFEt\0i\0", 6))), "u16.csv",
                     "UTF-16", "UTF-8");
}

TEST(GloveCsvForms, QuotedHeaderAndDataCells) {
  TempDir dir;
  GloveCsvForm form;
  expect_plain(read(dir.write("q.csv",
                              "\"time\", \"a\" ,\"b\"\n\"0\",\"1.5\",10\n0.01,2.5,\"11\"\n"
                              "0.02,3.5,12\n"),
                    &form));
  EXPECT_TRUE(form.quoted);
  // A quote inside a name, and the separator inside quotes, stay part of the name.
  const GloveTake odd = read(dir.write("odd.csv", "time,\"say \"\"hi\"\"\",\"x,y\"\n0,1,2\n"));
  EXPECT_EQ(odd.sensors, (std::vector<std::string>{"say \"hi\"", "x,y"}));
  EXPECT_INPUT_ERROR(read(dir.write("open.csv", "time,\"a\n0,1\n")), "open.csv:line 1",
                     "quote is not closed");
  EXPECT_INPUT_ERROR(read(dir.write("after.csv", "time,\"a\"b\n0,1\n")), "after.csv:line 1",
                     "text after the closing quote of header cell 2");
}

TEST(GloveCsvForms, SemicolonAndTabSeparatorsWithDecimalCommas) {
  TempDir dir;
  GloveCsvForm form;
  expect_plain(
      read(dir.write("semi.csv", "time;a;b\n0;1,5;10\n0,01;2,5;11\n0,02;3.5;12\n"), &form));
  EXPECT_EQ(form.separator, ';');
  EXPECT_TRUE(form.decimal_comma);
  expect_plain(
      read(dir.write("tab.csv", "time\ta\tb\n0\t1.5\t10\n0.01\t2.5\t11\n0.02\t3.5\t12\n"), &form));
  EXPECT_EQ(form.separator, '\t');
  EXPECT_FALSE(form.decimal_comma);
  EXPECT_STREQ(separator_name('\t'), "tab");
  // One mark per number: "1.234,5" is no number in any locale glovebake reads.
  EXPECT_INPUT_ERROR(read(dir.write("both.csv", "time;a\n0;1.234,5\n")), "both.csv:line 2",
                     "column 'a'", "\"1.234,5\" is not a number");
}

TEST(GloveCsvForms, TimeIsMatchedInAnyCase) {
  TempDir dir;
  GloveCsvForm form;
  expect_plain(read(dir.write("T.csv", "Time,a,b\n0,1.5,10\n0.01,2.5,11\n0.02,3.5,12\n"), &form));
  EXPECT_EQ(form.time_column, "Time");
  EXPECT_INPUT_ERROR(read(dir.write("two.csv", "Time,a,TIME\n0,1,2\n")), "two.csv:line 1",
                     "two time columns, 'Time' and 'TIME'");
}

TEST(GloveCsvForms, MessagesNameTheRealProblem) {
  TempDir dir;
  // The header says ',' and the rows say ';': the count error says so (it used to be only
  // "expected 3 cells, found 1").
  EXPECT_INPUT_ERROR(read(dir.write("mixed.csv", "time,a,b\n0;1;2\n")), "mixed.csv:line 2",
                     "expected 3 cells, found 1",
                     "the header is separated by ',', this line by ';'");
  // No time column: the columns as read and their separator, and a hint for a likely one.
  EXPECT_INPUT_ERROR(read(dir.write("stamp.csv", "Timestamp,a\n0,1\n")), "stamp.csv:line 1",
                     "no 'time' column", "its 2 columns, separated by ',', are 'Timestamp', 'a'",
                     "map it with --columns (\"Timestamp\": \"time\")");
}

TEST(GloveCsvForms, ColumnMapRenamesTheGlovesNames) {
  TempDir dir;
  const auto map_file = dir.write(
      "cols.json",
      R"({"format": "glovebake-columns/1", "columns": {"Stamp": "time", "ch0": "a", "ch1": "b",
          "absent": "c"}})");
  const ColumnMap map = read_column_map(map_file);
  EXPECT_EQ(map.source, map_file.string());
  ASSERT_EQ(map.columns.size(), 4u);
  GloveCsvForm form;
  expect_plain(
      read(dir.write("g.csv", "Stamp,ch0,ch1\n0,1.5,10\n0.01,2.5,11\n0.02,3.5,12\n"), &form, map));
  EXPECT_EQ(form.time_column, "Stamp");
  EXPECT_EQ(form.renamed.size(), 3u);
  // Errors in the data still name the column as the file has it.
  EXPECT_INPUT_ERROR(read(dir.write("bad.csv", "Stamp,ch0,ch1\n0,x,1\n"), nullptr, map),
                     "bad.csv:line 2", "column 'ch0'");
  // A mapped name meeting a column the file already has.
  EXPECT_INPUT_ERROR(read(dir.write("dup.csv", "time,ch0,a\n0,1,2\n"), nullptr, map),
                     "dup.csv:line 1", "column 'a' appears twice (columns 2 and 3)",
                     "cols.json renamed columns");
}

TEST(GloveCsvForms, ColumnMapFileErrorsNameThePointer) {
  TempDir dir;
  EXPECT_INPUT_ERROR(read_column_map(dir.write("f.json", R"({"format": "x", "columns": {}})")),
                     "f.json:/format", "glovebake-columns/1");
  EXPECT_INPUT_ERROR(read_column_map(dir.write(
                         "k.json", R"({"format": "glovebake-columns/1", "columns": {}, "x": 1})")),
                     "k.json:/x", "unknown key");
  EXPECT_INPUT_ERROR(read_column_map(dir.write(
                         "n.json", R"({"format": "glovebake-columns/1", "columns": {"a": 3}})")),
                     "n.json:/columns/a", "expected a string");
  EXPECT_INPUT_ERROR(
      read_column_map(dir.write(
          "two.json", R"({"format": "glovebake-columns/1", "columns": {"a": "s", "b": "s"}})")),
      "two.json:/columns/b", "\"b\" and \"a\" both map to \"s\"");
  EXPECT_INPUT_ERROR(
      read_column_map(dir.write("e.json", R"({"format": "glovebake-columns/1", "columns": {}})")),
      "e.json:/columns", "no columns");
}

// Time in milliseconds read as seconds was a 4000 s take at 0.12 Hz, baked without a word.
TEST(GloveCsvForms, MillisecondsAreRefusedUnlessTheUnitIsGiven) {
  TempDir dir;
  std::string text = "time,a\n";
  for (int k = 0; k < 50; ++k) text += std::to_string(k * 8.333) + ",1\n";
  const auto file = dir.write("ms.csv", text);
  GloveCsvOptions unknown;
  unknown.time_unit.reset();
  EXPECT_INPUT_ERROR(read_glove_csv(file, unknown), "ms.csv:line 1, column 'time'",
                     "time steps of 8.333 (median) read as seconds are a 0.12 Hz glove",
                     "look like ms (120 Hz)", "give --time-unit ms");
  GloveCsvOptions ms;
  ms.time_unit = TimeUnit::ms;
  GloveCsvForm form;
  const GloveTake take = read_glove_csv(file, ms, &form);
  EXPECT_EQ(form.time_unit, TimeUnit::ms);
  EXPECT_NEAR(take.times_s[1], 0.008333, 1e-12);
  EXPECT_NEAR(take.times_s.back(), 49 * 0.008333, 1e-12);
  // Explicit seconds read them as written; microseconds are recognised as such.
  EXPECT_EQ(read_glove_csv(file).times_s[1], 8.333);
  EXPECT_EQ(looks_like_time_unit(std::vector<double>{0, 8333, 16666, 25000}), TimeUnit::us);
  EXPECT_EQ(looks_like_time_unit(std::vector<double>{0, 1.0 / 120, 2.0 / 120}), std::nullopt);
  // A 2 Hz take in seconds is below any glove's rate but is no ms take either (0.5 s steps).
  EXPECT_EQ(looks_like_time_unit(std::vector<double>{0, 0.5, 1.0}), std::nullopt);
}

}  // namespace
}  // namespace glovebake
