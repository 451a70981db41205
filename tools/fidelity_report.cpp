// glovebake-fidelity: dense ground-truth accuracy of the completion methods across families of
// simulated hands and on the sample hand over several settings, negative-example detection
// precision/recall, and a point-joint baseline, as Markdown (docs/fidelity.md;
// evaluation/fidelity.h, evaluation/hand_family.h).
//   glovebake-fidelity [--postures N] [--hands N] [-o FILE]   (FILE "-" = standard output)

#include <algorithm>
#include <charconv>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "evaluation/fidelity.h"

namespace {

constexpr int kExitUsage = 2;
constexpr int kExitOutput = 4;
constexpr int kExitInternal = 70;
constexpr const char* kUsage =
    "usage: glovebake-fidelity [--postures N] [--hands N] [-o FILE]\n"
    "  --postures N  dense ground-truth postures per hand, >= 1 (default 300)\n"
    "  --hands N     hands per hand family, >= 0 (default 30; 0 = the sample settings only)\n"
    "  -o FILE       Markdown output (default docs/fidelity.md; - for standard output)\n";

bool parse_int(std::string_view text, int& value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end == text.data() + text.size();
}

}  // namespace

int main(int argc, char** argv) {
  int postures = 300;
  int hands = 30;
  std::string output = "docs/fidelity.md";
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::cout << kUsage;
      return 0;
    }
    const bool known = arg == "--postures" || arg == "--hands" || arg == "-o";
    if (!known || i + 1 >= argc) {
      std::cerr << "glovebake-fidelity: " << (known ? "missing value for " : "unknown argument ")
                << arg << "\n"
                << kUsage;
      return kExitUsage;
    }
    const std::string_view value = argv[++i];
    const bool ok = arg == "-o"        ? !value.empty()
                    : arg == "--hands" ? parse_int(value, hands) && hands >= 0
                                       : parse_int(value, postures) && postures >= 1;
    if (arg == "-o") output = value;
    if (!ok) {
      std::cerr << "glovebake-fidelity: bad value for " << arg << ": " << value << "\n" << kUsage;
      return kExitUsage;
    }
  }
  try {
    // Every hand is independent: one per core (the report is the same for any count).
    const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
    std::optional<glovebake::FamilyOptions> family;
    if (hands > 0) family = glovebake::FamilyOptions{hands, postures, 60, threads};
    const glovebake::FidelityReport report = glovebake::compute_fidelity(postures, family);
    const std::string command = "glovebake-fidelity --postures " + std::to_string(postures) +
                                " --hands " + std::to_string(hands) + " -o " + output;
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
