#pragma once
// A small, strict command-line parser: options are declared by the command as it reads them,
// and finish() rejects anything left over, so a typo is an error rather than ignored.

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace glovebake::cli {

/// A mistake on the command line; main prints it with the command's usage and exits 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// `text` as a finite number; UsageError "OPTION expects a number, got 'TEXT'" otherwise.
double parse_number(const std::string& option, std::string_view text);

class Args {
 public:
  explicit Args(std::vector<std::string> tokens)
      : tokens_(std::move(tokens)), used_(tokens_.size(), false) {}

  /// --name VALUE, --name=VALUE or the short form; the last one wins. Throws without a value.
  std::optional<std::string> option(const std::string& name, const std::string& short_name = "");
  /// Every value of a repeatable option; values may also be comma separated.
  std::vector<std::string> options(const std::string& name);
  /// A flag without value.
  bool flag(const std::string& name, const std::string& short_name = "");
  /// Option parsed as a number, with a clear error when it is not one.
  std::optional<double> number(const std::string& name, const std::string& short_name = "");
  /// What is left after all options were read, in order.
  std::vector<std::string> positionals();
  /// Throws UsageError for any unread token that looks like an option.
  void finish();

  bool wants_help() const;

 private:
  std::vector<std::string> tokens_;
  std::vector<bool> used_;
};

}  // namespace glovebake::cli
