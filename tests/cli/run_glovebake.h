#pragma once
// The glovebake program built with the suite (GLOVEBAKE_PROGRAM), run through the shell, with
// what it printed: the end-to-end tests' one way to call it.

#include <chrono>
#include <filesystem>
#include <string>

#include "tests/external_tools.h"
#include "tests/temp_dir.h"

namespace glovebake::testing {

struct Invocation {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

/// With a `limit`, stopped (exit 124) after it: for a run that waits on something outside.
inline Invocation glovebake(const std::string& arguments,
                            std::chrono::seconds limit = std::chrono::seconds(0)) {
  const std::string bound =
      limit.count() > 0 ? "timeout -k 10 " + std::to_string(limit.count()) + " " : "";
  Invocation run;
  run.exit_code = run_command(bound + std::string(GLOVEBAKE_PROGRAM) + " " + arguments, run.output);
  return run;
}

/// Whether `text` (a command's output, a file) contains `part`.
inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// The end-to-end suites' data: the sample hand written to DIR/s and calibrated with the
/// defaults into DIR/model.json. The first step that fails, with what it printed, or exit 0.
inline Invocation calibrated_sample(const std::filesystem::path& dir) {
  Invocation run = glovebake("sample -o " + shell_quoted(dir / "s"));
  if (run.exit_code != 0) return run;
  return glovebake("calibrate " + shell_quoted(dir / "s/hand.json") + " " +
                   shell_quoted(dir / "s/examples.json") + " -o " +
                   shell_quoted(dir / "model.json"));
}

/// A rendered frame's bytes with its EXR header's capDate (OpenImageIO's DateTime: when the
/// frame was written) blanked: the one thing two renders of the same frame differ in.
inline std::string exr_without_date(const std::filesystem::path& file) {
  std::string bytes = read_text(file);
  const std::string key("capDate\0string\0", 15);
  const std::size_t at = bytes.find(key);
  const std::size_t start = at + key.size() + 4;  // after the value's 4-byte length
  if (at != std::string::npos && start + 19 <= bytes.size())
    for (std::size_t i = start; i < start + 19; ++i) bytes[i] = '-';
  return bytes;
}

}  // namespace glovebake::testing
