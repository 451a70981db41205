#pragma once
// Small helpers shared by the text importers (CSV, TRC): line reading and strict numbers.

#include <cctype>
#include <charconv>
#include <cmath>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace glovebake::text {

/// Reads one line, dropping a trailing '\r' (CRLF files). Returns false at end of file.
inline bool read_line(std::istream& in, std::string& line) {
  if (!std::getline(in, line)) return false;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
}

/// `s` in lower case (ASCII).
inline std::string lowercase(std::string_view s) {
  std::string lower(s);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower;
}

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

/// Splits on `separator`, trimming spaces, tabs and carriage returns around each cell.
inline std::vector<std::string_view> split(std::string_view line, char separator) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  for (;;) {
    std::size_t end = line.find(separator, start);
    cells.push_back(trim(line.substr(start, end == std::string_view::npos ? end : end - start)));
    if (end == std::string_view::npos) return cells;
    start = end + 1;
  }
}

/// The whole cell as a finite double, or nullopt when it is not exactly one number.
inline std::optional<double> parse_finite(std::string_view cell) {
  if (!cell.empty() && cell.front() == '+') cell.remove_prefix(1);
  double value = 0.0;
  auto [end, error] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (error != std::errc() || end != cell.data() + cell.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

/// "nan" in any case, optionally signed (OpenSim writes "nan", pose2sim "NaN", C printf "-nan").
inline bool is_nan_text(std::string_view cell) {
  if (!cell.empty() && (cell.front() == '-' || cell.front() == '+')) cell.remove_prefix(1);
  return cell.size() == 3 && std::tolower(static_cast<unsigned char>(cell[0])) == 'n' &&
         std::tolower(static_cast<unsigned char>(cell[1])) == 'a' &&
         std::tolower(static_cast<unsigned char>(cell[2])) == 'n';
}

/// A cell quoted for an error message: at most 40 characters, unprintable bytes as '?'.
inline std::string shown(std::string_view cell) {
  constexpr std::size_t kMaxShown = 40;
  std::string text;
  for (char c : cell.substr(0, kMaxShown))
    text += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  if (cell.size() > kMaxShown) text += "...";
  return "\"" + text + "\"";
}

/// Why parse_finite(cell) failed, as "<what> is empty" / "<what> \"x\" is not a number" / ...
inline std::string number_problem(std::string_view cell, std::string_view what) {
  if (cell.empty()) return std::string(what) + " is empty";
  std::string_view digits = cell.front() == '+' ? cell.substr(1) : cell;
  double value = 0.0;
  auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  const std::string prefix = std::string(what) + " " + shown(cell);
  if (error == std::errc::result_out_of_range) return prefix + " is out of range";
  if (error != std::errc() || end != digits.data() + digits.size())
    return prefix + " is not a number";
  return prefix + " is not finite";
}

/// Shortest decimal text that parses back to exactly `value`.
inline std::string format_exact(double value) {
  char buffer[32];
  auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return error == std::errc() ? std::string(buffer, end) : std::string("nan");
}

}  // namespace glovebake::text
