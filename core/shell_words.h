#pragma once
// Words for a POSIX shell: what command lines the program prints or writes into scripts use.

#include <string>
#include <vector>

namespace glovebake {

/// `text` in single quotes, each ' written as '\'' (safe for any bytes but NUL).
inline std::string shell_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// `argv` as one shell command line, every word quoted.
inline std::string shell_command(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& word : argv) line += (line.empty() ? "" : " ") + shell_quoted(word);
  return line;
}

}  // namespace glovebake
