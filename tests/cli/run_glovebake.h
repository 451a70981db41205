#pragma once
// The glovebake program built with the suite (GLOVEBAKE_PROGRAM), run through the shell, with
// what it printed: the end-to-end tests' one way to call it.

#include <chrono>
#include <filesystem>
#include <string>

#include "tests/external_tools.h"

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

}  // namespace glovebake::testing
