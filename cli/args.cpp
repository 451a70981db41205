#include "cli/args.h"

#include <charconv>
#include <cmath>

namespace glovebake::cli {

std::optional<std::string> Args::option(const std::string& name, const std::string& short_name) {
  std::optional<std::string> value;
  for (std::size_t i = 0; i < tokens_.size(); ++i) {
    if (used_[i]) continue;
    const std::string& t = tokens_[i];
    if (t == name || (!short_name.empty() && t == short_name)) {
      if (i + 1 >= tokens_.size()) throw UsageError(t + " needs a value");
      used_[i] = used_[i + 1] = true;
      value = tokens_[++i];
    } else if (t.rfind(name + "=", 0) == 0) {
      used_[i] = true;
      value = t.substr(name.size() + 1);
    }
  }
  return value;
}

std::vector<std::string> Args::options(const std::string& name) {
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
  return values;
}

bool Args::flag(const std::string& name, const std::string& short_name) {
  bool found = false;
  for (std::size_t i = 0; i < tokens_.size(); ++i) {
    if (!used_[i] && (tokens_[i] == name || (!short_name.empty() && tokens_[i] == short_name))) {
      used_[i] = true;
      found = true;
    }
  }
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
    if (!used_[i]) throw UsageError("unknown option '" + tokens_[i] + "'");
  }
}

bool Args::wants_help() const {
  for (const auto& t : tokens_) {
    if (t == "--help" || t == "-h") return true;
  }
  return false;
}

}  // namespace glovebake::cli
