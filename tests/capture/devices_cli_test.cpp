// Runs the real glovebake program: `devices` through hidapi, and capture's error before files.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <regex>
#include <string>

#include "tests/temp_dir.h"

namespace glovebake {
namespace {

struct ProgramRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

ProgramRun run_program(const std::string& arguments) {
  const std::string command =
      std::string("'") + GLOVEBAKE_CLI + "' " + arguments + " 2>&1 </dev/null";
  ProgramRun result;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return result;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) result.output.append(buffer, n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

TEST(DevicesCommand, ListsOrSaysNone) {
  const ProgramRun r = run_program("devices");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // No device here is a valid outcome; either way the first line says what was found.
  const std::regex first_line(R"(^(no HID devices found \(.*\)|[0-9]+ HID devices?:)\n)");
  EXPECT_TRUE(std::regex_search(r.output, first_line)) << r.output;
  if (r.output.rfind("no HID devices", 0) != 0) {
    EXPECT_TRUE(
        std::regex_search(r.output, std::regex(R"(\n  [0-9a-f]{4}:[0-9a-f]{4}  manufacturer )")))
        << r.output;
  }
  const std::regex serial_line(R"(\n(no serial ports found \(.*\)|[0-9]+ serial ports?:)\n)");
  EXPECT_TRUE(std::regex_search(r.output, serial_line)) << r.output;
}

TEST(CaptureCommand, MissingDeviceIsAnErrorBeforeAnyFile) {
  testing::TempDir dir;
  const auto out = dir / "take.csv";
  // ffff:fffe is no real device; the shipped profile is found by its bare name.
  const ProgramRun r =
      run_program("capture --profile generic --device ffff:fffe -o '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("ffff:fffe: no such HID device"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(CaptureCommand, SerialPortErrorsComeBeforeAnyFile) {
  testing::TempDir dir;
  const auto out = dir / "take.csv";
  ProgramRun r = run_program("capture --profile vmg30 --serial /nonexistent/ttyUSB9 -o '" +
                             out.string() + "'");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/ttyUSB9: cannot open the serial port"), std::string::npos)
      << r.output;
  r = run_program("capture --profile vmg30 -o '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("is for a serial glove: give its port, e.g. --serial /dev/ttyUSB0"),
            std::string::npos)
      << r.output;
  r = run_program("capture --profile generic --serial /dev/ttyUSB0 -o '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--serial needs a serial glove's profile"), std::string::npos)
      << r.output;
  r = run_program("capture --profile vmg30 --serial /dev/ttyUSB0 --path /dev/hidraw0 -o '" +
                  out.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(CaptureCommand, LiveOptionsGoTogether) {
  testing::TempDir dir;
  const std::string out = " -o '" + (dir / "take.csv").string() + "'";
  ProgramRun r = run_program("capture --profile generic --device ffff:fffe --live 0" + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--live needs --model MODEL.json"), std::string::npos) << r.output;
  r = run_program("capture --profile generic --device ffff:fffe --model m.json" + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--model and --live-bind go with --live PORT"), std::string::npos)
      << r.output;
  r = run_program("capture --profile generic --device ffff:fffe --live 70000 --model m.json" + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = run_program("capture --replay x.hidlog --profile generic --live 0 --model m.json" + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--replay with --live plays the log to the preview"), std::string::npos)
      << r.output;
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(CaptureCommand, BadProfileIsAnInputErrorWithPointer) {
  testing::TempDir dir;
  const auto profile = dir.write(
      "p.json",
      R"({"format": "glovebake-glove-profile/1", "name": "x", "channels": [{"name": "a", "byte": 1}]})");
  const ProgramRun r = run_program("capture --profile '" + profile.string() +
                                   "' --device ffff:fffe -o '" + (dir / "t.csv").string() + "'");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("p.json:/channels/0: missing \"bits\""), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "t.csv"));
}

}  // namespace
}  // namespace glovebake
