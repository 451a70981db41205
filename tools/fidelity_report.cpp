// glovebake-fidelity: dense ground-truth accuracy of every completion method on the sample
// hand over several seeds and noise settings, negative-example detection precision/recall,
// and a point-joint baseline, as Markdown (docs/fidelity.md; evaluation/fidelity.h).
//   glovebake-fidelity [--postures N] [-o FILE]   (FILE "-" = standard output)

#include <charconv>
#include <exception>
#include <iostream>
#include <string>
#include <string_view>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "evaluation/fidelity.h"

namespace {

constexpr int kExitUsage = 2;
constexpr int kExitOutput = 4;
constexpr int kExitInternal = 70;
constexpr const char* kUsage =
    "usage: glovebake-fidelity [--postures N] [-o FILE]\n"
    "  --postures N  dense ground-truth postures per seed, >= 1 (default 300)\n"
    "  -o FILE       Markdown output (default docs/fidelity.md; - for standard output)\n";

bool parse_int(std::string_view text, int& value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end == text.data() + text.size();
}

}  // namespace

int main(int argc, char** argv) {
  int postures = 300;
  std::string output = "docs/fidelity.md";
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::cout << kUsage;
      return 0;
    }
    const bool known = arg == "--postures" || arg == "-o";
    if (!known || i + 1 >= argc) {
      std::cerr << "glovebake-fidelity: " << (known ? "missing value for " : "unknown argument ")
                << arg << "\n"
                << kUsage;
      return kExitUsage;
    }
    const std::string_view value = argv[++i];
    const bool ok = arg == "-o" ? !value.empty() : parse_int(value, postures) && postures >= 1;
    if (arg == "-o") output = value;
    if (!ok) {
      std::cerr << "glovebake-fidelity: bad value for " << arg << ": " << value << "\n" << kUsage;
      return kExitUsage;
    }
  }
  try {
    const glovebake::FidelityReport report = glovebake::compute_fidelity(postures);
    const std::string command =
        "glovebake-fidelity --postures " + std::to_string(postures) + " -o " + output;
    const std::string text = glovebake::format_fidelity_markdown(report, command);
    if (output == "-") {
      std::cout << text;
      return std::cout.flush() ? 0 : kExitOutput;
    }
    glovebake::AtomicFile file(output);
    file.stream() << text;
    file.commit();
  } catch (const glovebake::OutputError& e) {
    std::cerr << "glovebake-fidelity: " << e.what() << "\n";
    return kExitOutput;
  } catch (const std::exception& e) {  // InputError cannot come from the sample's own data
    std::cerr << "glovebake-fidelity: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return 0;
}
