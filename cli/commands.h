#pragma once
// The glovebake commands. Each reads its arguments, calls the libraries and prints; main maps
// exceptions to exit codes.

#include <string>

#include "cli/args.h"

namespace glovebake::cli {

struct Command {
  const char* name;
  const char* summary;  // one line for `glovebake --help`
  std::string usage;    // full text for `glovebake NAME --help`
  int (*run)(Args& args);
};

extern const Command kInspectCommand;
extern const Command kConvertCommand;
extern const Command kCalibrateCommand;
extern const Command kPredictCommand;
extern const Command kEvaluateCommand;
extern const Command kBakeCommand;
extern const Command kPoseCommand;
extern const Command kSampleCommand;
extern const Command kDemoCommand;
extern const Command kDevicesCommand;
extern const Command kCaptureCommand;
extern const Command kBatchCommand;
extern const Command kBlenderScriptCommand;
extern const Command kViewCommand;
extern const Command kRenderCommand;
extern const Command kSheetCommand;
extern const Command kRigCommand;
extern const Command kExamplesCommand;
extern const Command kPlanCommand;
extern const Command kSegmentCommand;

}  // namespace glovebake::cli
