#include "cli/args.h"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace glovebake::cli {
namespace {

// Optimal string alignment distance: insertions, deletions, substitutions and transpositions
// of neighbours (the typos people make: "tolerence", "bkae") each count one.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[a.size()][b.size()];
}

std::string without_dashes(const std::string& name) {
  const std::size_t start = name.find_first_not_of('-');
  return start == std::string::npos ? std::string() : name.substr(start);
}

}  // namespace

std::string nearest_name(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string bare = without_dashes(word);
  if (bare.empty()) return {};
  std::string best;
  std::size_t best_distance = std::string::npos;
  std::vector<std::string> prefixed;
  for (const std::string& candidate : candidates) {
    const std::string other = without_dashes(candidate);
    if (other.size() < 2) continue;  // -o, -j: any one letter is "close" to them
    if (bare.size() >= 3 && other.rfind(bare, 0) == 0) prefixed.push_back(candidate);
    const std::size_t distance = edit_distance(bare, other);
    if (distance < best_distance) best = candidate, best_distance = distance;
  }
  // The start of exactly one name ("--long-take-r"); else close: at most 2 edits, and fewer
  // than half the word (so "ab" does not suggest "up").
  if (prefixed.size() == 1) return prefixed[0];
  if (best_distance <= 2 && 2 * best_distance < bare.size()) return best;
  return {};
}

void Args::known(const std::string& name, const std::string& short_name) {
  known_.push_back(name);
  if (!short_name.empty()) known_.push_back(short_name);
}

std::optional<std::string> Args::option(const std::string& name, const std::string& short_name) {
  known(name, short_name);
  std::optional<std::string> value;
  std::string given;  // how it was spelled the first time
  for (std::size_t i = 0; i < tokens_.size(); ++i) {
    if (used_[i]) continue;
    const std::string& t = tokens_[i];
    std::optional<std::string> found;
    if (t == name || (!short_name.empty() && t == short_name)) {
      if (i + 1 >= tokens_.size()) throw UsageError(t + " needs a value");
      used_[i] = used_[i + 1] = true;
      found = tokens_[++i];
    } else if (t.rfind(name + "=", 0) == 0) {
      used_[i] = true;
      found = t.substr(name.size() + 1);
    }
    if (!found) continue;
    const std::string spelled = t.substr(0, t.find('='));
    if (value) {
      throw UsageError(name + " is given twice (" + given + " " + *value + ", " + spelled + " " +
                       *found + "); give it once");
    }
    value = std::move(found);
    given = spelled;
  }
  if (value) given_.push_back({name, {*value}});
  return value;
}

std::vector<std::string> Args::options(const std::string& name) {
  known(name, "");
  std::vector<std::string> values;
  for (std::size_t i = 0; i < tokens_.size(); ++i) {
    if (used_[i]) continue;
    std::string raw;
    if (tokens_[i] == name) {
      if (i + 1 >= tokens_.size()) throw UsageError(name + " needs a value");
      used_[i] = true;
      // Values follow until the next option: --use a b c
      while (i + 1 < tokens_.size() && tokens_[i + 1].rfind("-", 0) != 0) {
        used_[++i] = true;
        raw += (raw.empty() ? "" : ",") + tokens_[i];
      }
      if (raw.empty()) throw UsageError(name + " needs a value");
    } else if (tokens_[i].rfind(name + "=", 0) == 0) {
      used_[i] = true;
      raw = tokens_[i].substr(name.size() + 1);
    } else {
      continue;
    }
    std::size_t start = 0;
    while (start <= raw.size()) {
      std::size_t end = raw.find(',', start);
      if (end == std::string::npos) end = raw.size();
      if (end > start) values.push_back(raw.substr(start, end - start));
      start = end + 1;
    }
  }
  if (!values.empty()) given_.push_back({name, values});
  return values;
}

bool Args::flag(const std::string& name, const std::string& short_name) {
  known(name, short_name);
  bool found = false;
  for (std::size_t i = 0; i < tokens_.size(); ++i) {
    if (!used_[i] && (tokens_[i] == name || (!short_name.empty() && tokens_[i] == short_name))) {
      used_[i] = true;
      found = true;
    }
  }
  if (found) given_.push_back({name, {}});
  return found;
}

double parse_number(const std::string& option, std::string_view text) {
  double value = 0;
  auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    throw UsageError(option + " expects a number, got '" + std::string(text) + "'");
  }
  return value;
}

std::optional<double> Args::number(const std::string& name, const std::string& short_name) {
  auto text = option(name, short_name);
  if (!text) return std::nullopt;
  return parse_number(name, *text);
}

std::vector<std::string> Args::positionals() {
  std::vector<std::string> rest;
  for (std::size_t i = 0; i < tokens_.size(); ++i) {
    if (used_[i]) continue;
    if (tokens_[i].size() > 1 && tokens_[i][0] == '-') continue;  // reported by finish()
    used_[i] = true;
    rest.push_back(tokens_[i]);
  }
  return rest;
}

void Args::finish() {
  for (std::size_t i = 0; i < tokens_.size(); ++i) {
    if (used_[i]) continue;
    const std::string& token = tokens_[i];
    std::string message = "unknown option '" + token + "'";
    if (token.size() > 1 && token[0] == '-') {
      const std::string meant = nearest_name(token.substr(0, token.find('=')), known_);
      if (!meant.empty()) message += " (did you mean " + meant + "?)";
    }
    throw UsageError(message);
  }
}

bool Args::wants_help() const {
  for (const auto& t : tokens_) {
    if (t == "--help" || t == "-h") return true;
  }
  return false;
}

}  // namespace glovebake::cli
