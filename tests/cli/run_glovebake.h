#pragma once
// The glovebake program built with the suite (GLOVEBAKE_PROGRAM), run through the shell, with
// what it printed: the end-to-end tests' one way to call it.

#include <string>

#include "tests/external_tools.h"

namespace glovebake::testing {

struct Invocation {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

inline Invocation glovebake(const std::string& arguments) {
  Invocation run;
  run.exit_code = run_command(std::string(GLOVEBAKE_PROGRAM) + " " + arguments, run.output);
  return run;
}

}  // namespace glovebake::testing
