#pragma once
// A small, strict command-line parser: options are declared by the command as it reads them,
// and finish() rejects anything left over, so a typo is an error rather than ignored.

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace glovebake::cli {

/// A mistake on the command line; main prints it in one line, points at the command's --help
/// and exits 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// `text` as a finite number; UsageError "OPTION expects a number, got 'TEXT'" otherwise.
double parse_number(const std::string& option, std::string_view text);

/// The candidate a user most likely meant by `word` (a typo within a small edit distance, or a
/// prefix of exactly one candidate), or "" when none is close: the "did you mean" of unknown
/// commands and options.
std::string nearest_name(const std::string& word, const std::vector<std::string>& candidates);

/// An option as the command read it: its long name and its values (none for a flag; a
/// repeatable option's values in order).
struct GivenOption {
  std::string name;
  std::vector<std::string> values;
};

class Args {
 public:
  explicit Args(std::vector<std::string> tokens)
      : tokens_(std::move(tokens)), used_(tokens_.size(), false) {}

  /// --name VALUE, --name=VALUE or the short form, given at most once: UsageError without a
  /// value or when given twice (`-o a -o b` is a mistake, not "the last one wins").
  std::optional<std::string> option(const std::string& name, const std::string& short_name = "");
  /// Every value of a repeatable option; values may also be comma separated.
  std::vector<std::string> options(const std::string& name);
  /// A flag without value.
  bool flag(const std::string& name, const std::string& short_name = "");
  /// Option parsed as a number, with a clear error when it is not one.
  std::optional<double> number(const std::string& name, const std::string& short_name = "");
  /// What is left after all options were read, in order.
  std::vector<std::string> positionals();
  /// Throws UsageError for any unread token, suggesting the nearest option the command read
  /// ("unknown option '--tolerence-mm' (did you mean --tolerance-mm?)").
  void finish();

  bool wants_help() const;

  /// The options found so far, in the order the command read them: what a command that runs
  /// itself again elsewhere (batch --farm) passes on.
  const std::vector<GivenOption>& given() const { return given_; }

 private:
  void known(const std::string& name, const std::string& short_name);

  std::vector<std::string> tokens_;
  std::vector<bool> used_;
  std::vector<std::string> known_;  // every option name the command asked for
  std::vector<GivenOption> given_;
};

}  // namespace glovebake::cli
