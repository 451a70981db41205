// glovebake-table1: the paper's Table 1 experiment on the sample hand, as Markdown.
//   glovebake-table1 [--seed N] [--postures N] [-o FILE]   (FILE "-" = standard output)

#include <charconv>
#include <cstdint>
#include <exception>
#include <iostream>
#include <string>
#include <string_view>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "evaluation/table1.h"
#include "samples/sample_hand.h"

namespace {

constexpr int kExitUsage = 2;
constexpr int kExitOutput = 4;
constexpr int kExitInternal = 70;
constexpr const char* kUsage =
    "usage: glovebake-table1 [--seed N] [--postures N] [-o FILE]\n"
    "  --seed N      sample hand, random example choice and dense postures (default 1)\n"
    "  --postures N  dense ground-truth postures, >= 1 (default 300)\n"
    "  -o FILE       Markdown output (default docs/table1.md; - for standard output)\n";

template <typename T>
bool parse_number(std::string_view text, T& value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end == text.data() + text.size();
}

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t seed = 1;
  int postures = 300;
  std::string output = "docs/table1.md";
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::cout << kUsage;
      return 0;
    }
    const bool known = arg == "--seed" || arg == "--postures" || arg == "-o";
    if (!known || i + 1 >= argc) {
      std::cerr << "glovebake-table1: " << (known ? "missing value for " : "unknown argument ")
                << arg << "\n"
                << kUsage;
      return kExitUsage;
    }
    const std::string_view value = argv[++i];
    bool ok = true;
    if (arg == "--seed") ok = parse_number(value, seed);
    if (arg == "--postures") ok = parse_number(value, postures) && postures >= 1;
    if (arg == "-o") output = value;
    if (!ok || value.empty()) {
      std::cerr << "glovebake-table1: bad value for " << arg << ": " << value << "\n" << kUsage;
      return kExitUsage;
    }
  }

  try {
    glovebake::SampleOptions sample;
    sample.seed = seed;
    const glovebake::SampleHand hand(sample);
    glovebake::Table1Options options;
    options.seed = seed;
    options.dense_postures = postures;
    const glovebake::Table1Report report = glovebake::compute_table1(hand, options);
    const std::string command = "glovebake-table1 --seed " + std::to_string(seed) + " --postures " +
                                std::to_string(postures) + " -o " + output;
    const std::string markdown = glovebake::format_table1_markdown(report, command);
    if (output == "-") {
      std::cout << markdown;
      return std::cout.flush() ? 0 : kExitOutput;
    }
    glovebake::AtomicFile file(output);
    file.stream() << markdown;
    file.commit();
  } catch (const glovebake::OutputError& e) {
    std::cerr << "glovebake-table1: " << e.what() << "\n";
    return kExitOutput;
  } catch (const std::exception& e) {  // InputError cannot come from the sample's own data
    std::cerr << "glovebake-table1: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return 0;
}
