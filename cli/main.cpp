// glovebake: bake data-glove takes into glTF animation of a measured hand.

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <exception>
#include <iostream>
#include <span>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/version.h"

namespace glovebake::cli {
namespace {

// Exit codes: distinct per failure kind so scripts can tell them apart.
constexpr int kExitUsage = 2;
constexpr int kExitInput = 3;
constexpr int kExitOutput = 4;
constexpr int kExitInternal = 70;

const Command* const kCommands[] = {
    &kInspectCommand, &kConvertCommand, &kCalibrateCommand,     &kPredictCommand, &kEvaluateCommand,
    &kBakeCommand,    &kPoseCommand,    &kSampleCommand,        &kDemoCommand,    &kDevicesCommand,
    &kCaptureCommand, &kBatchCommand,   &kBlenderScriptCommand, &kViewCommand,    &kRenderCommand,
    &kSheetCommand,   &kRigCommand,     &kExamplesCommand,      &kPlanCommand,    &kSegmentCommand,
};

void print_overview(std::ostream& out) {
  out << "glovebake: bake data-glove takes into glTF animation of a measured hand\n\n"
         "usage: glovebake <command> [arguments]   (glovebake help <command> for details)\n\n"
         "commands:\n";
  for (const Command* c : kCommands) {
    out << "  " << c->name << std::string(16 - std::strlen(c->name), ' ') << c->summary << "\n";
  }
  out << "  help            this list, or a command's page: glovebake help <command>\n"
      << "\nexample: glovebake demo   (the sample hand, calibrated and baked; see README.md)\n"
      << "\nexit codes: 0 ok, " << kExitUsage << " usage, " << kExitInput << " bad input, "
      << kExitOutput << " cannot write output, " << kExitInternal
      << " internal error (docs/cli.md)\n";
}

const Command* find_command(const std::string& name) {
  for (const Command* c : kCommands) {
    if (name == c->name) return c;
  }
  return nullptr;
}

// "glovebake: unknown command 'bak' (did you mean 'bake'?)" and where the list is.
int unknown_command(const std::string& name) {
  std::vector<std::string> names;
  for (const Command* c : kCommands) names.emplace_back(c->name);
  names.emplace_back("help");
  const std::string meant = nearest_name(name, names);
  std::cerr << "glovebake: unknown command '" << name << "'"
            << (meant.empty() ? "" : " (did you mean '" + meant + "'?)") << "\n"
            << "see 'glovebake --help'\n";
  return kExitUsage;
}

int run(std::span<char*> argv) {
  const std::string first = argv.size() < 2 ? "" : argv[1];
  const bool help_itself = first == "help" && (argv.size() == 2 || std::string(argv[2]) == "help");
  if (argv.size() < 2 || first == "--help" || first == "-h" || help_itself) {
    print_overview(argv.size() < 2 ? std::cerr : std::cout);
    return argv.size() < 2 ? kExitUsage : 0;
  }
  if (first == "--version") {
    std::cout << kProgramVersion << "\n";
    return 0;
  }
  if (first == "help") {  // glovebake help COMMAND: the same page as COMMAND --help
    if (argv.size() > 3) {
      std::cerr << "glovebake help: expected one command, got " << argv.size() - 2 << "\n"
                << "see 'glovebake --help'\n";
      return kExitUsage;
    }
    const Command* command = find_command(argv[2]);
    if (!command) return unknown_command(argv[2]);
    std::cout << command->usage;
    return 0;
  }
  const Command* command = find_command(first);
  if (!command) return unknown_command(first);
  Args args(std::vector<std::string>(argv.begin() + 2, argv.end()));
  if (args.wants_help()) {
    std::cout << command->usage;
    return 0;
  }
  try {
    return command->run(args);
  } catch (const UsageError& e) {
    // One line and where the full page is: the page itself would bury the message.
    std::cerr << "glovebake " << command->name << ": " << e.what() << "\n"
              << "see 'glovebake " << command->name << " --help'\n";
    return kExitUsage;
  }
}

// A bake touches hundreds of MB of fresh memory; on a VM each 4 KiB page fault is expensive,
// and glibc only asks for transparent huge pages when told so at process start (the tunable
// is read by the dynamic loader). So the program re-executes itself once with
// glibc.malloc.hugetlb=1 added: 10x fewer page faults, about 2x faster bakes
// (docs/performance.md). GLOVEBAKE_HUGEPAGES=0 turns it off; if exec fails, run as is.
void use_huge_pages(char** argv) {
  const char* setting = std::getenv("GLOVEBAKE_HUGEPAGES");
  if (setting != nullptr) return;  // "0": off; anything else: this is the re-executed process
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  std::string value = tunables ? std::string(tunables) : std::string();
  if (value.find("glibc.malloc.hugetlb") != std::string::npos) return;  // the user's own choice
  value = (value.empty() ? "" : value + ":") + "glibc.malloc.hugetlb=1";
  if (::setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0 ||
      ::setenv("GLOVEBAKE_HUGEPAGES", "1", 1) != 0)
    return;
  ::execv("/proc/self/exe", argv);
  // exec failed (no /proc, say): carry on without; restore what the caller had.
  if (tunables) {
    ::setenv("GLIBC_TUNABLES", tunables, 1);
  } else {
    ::unsetenv("GLIBC_TUNABLES");
  }
  ::unsetenv("GLOVEBAKE_HUGEPAGES");
}

}  // namespace
}  // namespace glovebake::cli

int main(int argc, char** argv) {
  using namespace glovebake;
  glovebake::cli::use_huge_pages(argv);
  remove_temporaries_on_interrupt();
  try {
    return cli::run(std::span<char*>(argv, static_cast<std::size_t>(argc)));
  } catch (const InputError& e) {
    std::cerr << "glovebake: " << e.what() << "\n";
    return cli::kExitInput;
  } catch (const OutputError& e) {
    std::cerr << "glovebake: " << e.what() << "\n";
    return cli::kExitOutput;
  } catch (const SettingsError& e) {
    std::cerr << "glovebake: " << e.what() << "\n";
    return cli::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "glovebake: internal error: " << e.what() << "\n";
    return cli::kExitInternal;
  }
}
