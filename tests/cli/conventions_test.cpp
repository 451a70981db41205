// The command-line conventions (docs/cli.md): docs/cli.md's option table is every command's
// --help, both ways; `help COMMAND` is `COMMAND --help`; typos get a "did you mean"; a usage
// error is short; every page lists each option on a line of its own and has an example.

#include <gtest/gtest.h>

#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli/run_glovebake.h"
#include "tests/temp_dir.h"

namespace glovebake {
namespace {

using testing::glovebake;
using testing::Invocation;

const std::vector<std::string> kCommands = {
    "inspect", "convert", "calibrate", "predict",  "evaluate", "bake",           "pose",
    "sample",  "demo",    "devices",   "capture",  "batch",    "blender-script", "view",
    "render",  "sheet",   "rig",       "examples", "plan",     "segment"};

using testing::contains;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The options a --help page lists: lines "  -o, --output FILE  ..." or "  --json   ...".
std::set<std::string> listed_options(const std::string& help) {
  std::set<std::string> options;
  for (const std::string& line : lines_of(help)) {
    if (line.rfind("  -", 0) != 0) continue;
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word.back() == ',') {
      options.insert(word.substr(0, word.size() - 1));
      words >> word;
    }
    options.insert(word);
  }
  return options;
}

// Every --long option a page mentions anywhere (usage lines, prose), except in a backquoted
// cross-reference to another command (`glovebake capture --device`).
std::set<std::string> mentioned_options(const std::string& help) {
  const std::string text =
      std::regex_replace(help, std::regex("`glovebake [^`]*`"), std::string("`…`"));
  std::set<std::string> options;
  const std::regex option("(^|[^A-Za-z0-9_-])(--[a-z][a-z0-9-]*)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), option);
       it != std::sregex_iterator(); ++it)
    options.insert((*it)[2]);
  return options;
}

// docs/cli.md's table: per command, the flags its rows name ("every command" rows left out).
std::map<std::string, std::set<std::string>> documented_options() {
  std::map<std::string, std::set<std::string>> table;
  const std::string doc = testing::read_text(std::string(GLOVEBAKE_SOURCE_DIR) + "/docs/cli.md");
  const std::size_t start = doc.find("| flag | commands | meaning |");
  EXPECT_NE(start, std::string::npos) << "docs/cli.md has no option table";
  if (start == std::string::npos) return table;
  const std::regex flag("`(--?[a-z][a-z0-9-]*)`");
  for (const std::string& line : lines_of(doc.substr(start))) {
    if (line.rfind("| `-", 0) != 0) continue;
    const std::string row = std::regex_replace(line, std::regex("\\\\\\|"), std::string("/"));
    const std::size_t a = row.find('|', 1), b = row.find('|', a + 1);
    const std::string flags = row.substr(1, a - 1), commands = row.substr(a + 1, b - a - 1);
    if (contains(commands, "every command")) continue;
    std::istringstream names(std::regex_replace(commands, std::regex(","), " "));
    for (std::string command; names >> command;) {
      for (auto it = std::sregex_iterator(flags.begin(), flags.end(), flag);
           it != std::sregex_iterator(); ++it)
        table[command].insert((*it)[1]);
    }
  }
  return table;
}

std::string joined(const std::set<std::string>& names) {
  std::string text;
  for (const auto& n : names) text += (text.empty() ? "" : " ") + n;
  return text;
}

TEST(CliConventions, DocsTableIsEveryCommandsHelpBothWays) {
  const auto documented = documented_options();
  std::set<std::string> commands_in_doc;
  for (const auto& [command, options] : documented) commands_in_doc.insert(command);
  for (const std::string& command : kCommands) {
    SCOPED_TRACE(command);
    const Invocation help = glovebake(command + " --help");
    ASSERT_EQ(help.exit_code, 0) << help.output;
    const std::set<std::string> listed = listed_options(help.output);
    const auto it = documented.find(command);
    const std::set<std::string> in_doc =
        it == documented.end() ? std::set<std::string>{} : it->second;
    EXPECT_EQ(joined(listed), joined(in_doc))
        << "--help lists (left) what docs/cli.md's table gives the command (right)";
    // Nothing hides in prose: what a page mentions, it lists as an option.
    for (const std::string& option : mentioned_options(help.output)) {
      EXPECT_TRUE(listed.count(option)) << option << " is mentioned but not listed as an option";
    }
    commands_in_doc.erase(command);
  }
  EXPECT_TRUE(commands_in_doc.empty())
      << "docs/cli.md names unknown commands: " << joined(commands_in_doc);
}

TEST(CliConventions, HelpCommandIsTheCommandsHelpAndEveryPageHasAnExample) {
  for (const std::string& command : kCommands) {
    SCOPED_TRACE(command);
    const Invocation page = glovebake(command + " --help");
    const Invocation help = glovebake("help " + command);
    EXPECT_EQ(help.exit_code, 0) << help.output;
    EXPECT_EQ(help.output, page.output);
    EXPECT_TRUE(contains(page.output, "usage: glovebake " + command)) << page.output;
    const std::size_t example = page.output.find("\nexample: glovebake " + command);
    ASSERT_NE(example, std::string::npos) << page.output;
    const char after = page.output[example + 20 + command.size()];
    EXPECT_TRUE(after == ' ' || after == '\n') << page.output;
  }
  const Invocation overview = glovebake("help");
  EXPECT_EQ(overview.exit_code, 0);
  EXPECT_EQ(overview.output, glovebake("--help").output);
  EXPECT_EQ(overview.output, glovebake("help help").output);
  for (const std::string& command : kCommands)
    EXPECT_TRUE(contains(overview.output, "\n  " + command + " ")) << command;
  const Invocation unknown = glovebake("help bak");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_TRUE(contains(unknown.output, "did you mean 'bake'?")) << unknown.output;
}

TEST(CliConventions, DidYouMeanForUnknownCommandsAndOptions) {
  const Invocation bak = glovebake("bak model.json take.csv -o x.glb");
  EXPECT_EQ(bak.exit_code, 2);
  EXPECT_EQ(bak.output,
            "glovebake: unknown command 'bak' (did you mean 'bake'?)\nsee 'glovebake --help'\n");
  const Invocation swapped = glovebake("calbirate");
  EXPECT_EQ(swapped.exit_code, 2);
  EXPECT_TRUE(contains(swapped.output, "did you mean 'calibrate'?")) << swapped.output;
  const Invocation far = glovebake("frobnicate");
  EXPECT_EQ(far.exit_code, 2);
  EXPECT_FALSE(contains(far.output, "did you mean")) << far.output;

  // Options: what the command reads is what it suggests, checked before any file is read.
  const Invocation tolerance = glovebake("bake m.json t.csv -o x.glb --tolerence-mm 0.5");
  EXPECT_EQ(tolerance.exit_code, 2);
  EXPECT_TRUE(
      contains(tolerance.output, "unknown option '--tolerence-mm' (did you mean --tolerance-mm?)"))
      << tolerance.output;
  const Invocation with_value = glovebake("batch m.json takes -o out --rezero-exmaple=fist");
  EXPECT_TRUE(contains(with_value.output, "(did you mean --rezero-example?)")) << with_value.output;
  const Invocation prefix = glovebake("sample -o /nonexistent/s --long-take 10 --long-take-r 60");
  EXPECT_TRUE(contains(prefix.output, "(did you mean --long-take-rate?)")) << prefix.output;
  const Invocation nothing_near = glovebake("inspect --frob x");
  EXPECT_TRUE(contains(nothing_near.output, "unknown option '--frob'\n")) << nothing_near.output;
}

TEST(CliConventions, AUsageErrorIsOneLineAndWhereTheHelpIs) {
  for (const std::string& arguments :
       {std::string("bake"), std::string("calibrate a.json"), std::string("pose m.json"),
        std::string("bake m.json t.csv -o x.fbx"), std::string("batch m.json t -o o -j 0")}) {
    SCOPED_TRACE(arguments);
    const Invocation run = glovebake(arguments);
    EXPECT_EQ(run.exit_code, 2);
    const std::string command = arguments.substr(0, arguments.find(' '));
    const std::vector<std::string> lines = lines_of(run.output);
    ASSERT_EQ(lines.size(), 2u) << run.output;
    EXPECT_EQ(lines[0].rfind("glovebake " + command + ": ", 0), 0u) << run.output;
    EXPECT_EQ(lines[1], "see 'glovebake " + command + " --help'");
  }
}

}  // namespace
}  // namespace glovebake
