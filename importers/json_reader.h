#pragma once
// For the readers of glovebake's JSON formats (importers/, capture/ profiles): JSON access that
// reports the file and JSON pointer of whatever is wrong. Include it from .cpp files only, so
// nlohmann stays out of the public headers.

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <ios>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "core/errors.h"
#include "core/input_file.h"

namespace glovebake::importers {

using json = nlohmann::json;

class JsonReader {
 public:
  explicit JsonReader(std::filesystem::path path) : path_(std::move(path)) {}

  json parse() const {
    check_input_file(path_);
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw InputError(path_.string(), "", "cannot open");
    json root;
    DomWithErrorPlace sax(root);
    bool ok = false;
    try {
      ok = json::sax_parse(in, &sax);
    } catch (const std::ios_base::failure& e) {
      // libstdc++'s filebuf throws this when read() fails, e.g. on a directory (EISDIR).
      throw InputError(path_.string(), "", std::string("cannot read: ") + e.what());
    }
    if (!ok) {
      throw InputError(path_.string(), "byte " + std::to_string(sax.error_byte),
                       "invalid JSON: " + sax.error);
    }
    return root;
  }

  [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
    throw InputError(path_.string(), pointer.empty() ? "/" : pointer, what);
  }

  const json& member(const json& object, const std::string& pointer, const char* key) const {
    auto it = object.find(key);
    if (it == object.end()) fail(pointer, std::string("missing \"") + key + "\"");
    return *it;
  }

  std::string string(const json& value, const std::string& pointer) const {
    if (!value.is_string())
      fail(pointer, "expected a string, found " + std::string(value.type_name()));
    std::string s = value.get<std::string>();
    if (s.empty()) fail(pointer, "empty string");
    return s;
  }

  const json& array(const json& value, const std::string& pointer) const {
    if (!value.is_array())
      fail(pointer, "expected an array, found " + std::string(value.type_name()));
    return value;
  }

  const json& object(const json& value, const std::string& pointer) const {
    if (!value.is_object())
      fail(pointer, "expected an object, found " + std::string(value.type_name()));
    return value;
  }

  void only_keys(const json& object, const std::string& pointer,
                 std::initializer_list<const char*> keys) const {
    for (auto it = object.begin(); it != object.end(); ++it) {
      if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return it.key() == k; })) {
        fail(pointer + "/" + it.key(), "unknown key \"" + it.key() + "\"");
      }
    }
  }

  void format(const json& root, const char* expected) const {
    const std::string found = string(member(object(root, ""), "", "format"), "/format");
    if (found != expected)
      fail("/format", "expected \"" + std::string(expected) + "\", found \"" + found + "\"");
  }

  std::filesystem::path resolve(const std::string& relative) const {
    std::filesystem::path p(relative);
    return p.is_absolute() ? p : (path_.parent_path() / p).lexically_normal();
  }

  /// A file named by a string member, resolved against this file's folder. A NUL byte is
  /// refused: the system would open the path cut at it, another file than the one named.
  std::filesystem::path file(const json& value, const std::string& pointer) const {
    const std::string name = string(value, pointer);
    if (name.find('\0') != std::string::npos) fail(pointer, "a file name with a NUL byte");
    return resolve(name);
  }

  std::pair<double, double> interval(const json& value, const std::string& pointer) const {
    if (!value.is_array() || value.size() != 2 || !value[0].is_number() || !value[1].is_number()) {
      fail(pointer, "expected [start, end] (two numbers)");
    }
    auto range = std::make_pair(value[0].get<double>(), value[1].get<double>());
    if (!(range.first <= range.second)) fail(pointer, "start is after end");
    return range;
  }

  double number(const json& value, const std::string& pointer) const {
    if (!value.is_number())
      fail(pointer, "expected a number, found " + std::string(value.type_name()));
    return value.get<double>();
  }

  /// A fixed-size array of numbers, e.g. [x, y, z].
  template <std::size_t N>
  std::array<double, N> numbers(const json& value, const std::string& pointer) const {
    if (!value.is_array() || value.size() != N)
      fail(pointer, "expected an array of " + std::to_string(N) + " numbers");
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i)
      out[i] = number(value[i], pointer + "/" + std::to_string(i));
    return out;
  }

  const std::filesystem::path& path() const { return path_; }

 private:
  // nlohmann's DOM builder, which also keeps the byte and message of the first error instead of
  // throwing: json::parse throws a parse_error (with its byte) for bad syntax but an
  // out_of_range without one for a number beyond double ("1e400"); the SAX interface gets the
  // byte for both.
  class DomWithErrorPlace {
   public:
    explicit DomWithErrorPlace(json& root) : dom_(root, false) {}
    bool null() { return dom_.null(); }
    bool boolean(bool value) { return dom_.boolean(value); }
    bool number_integer(json::number_integer_t value) { return dom_.number_integer(value); }
    bool number_unsigned(json::number_unsigned_t value) { return dom_.number_unsigned(value); }
    bool number_float(json::number_float_t value, const json::string_t& text) {
      return dom_.number_float(value, text);
    }
    bool string(json::string_t& value) { return dom_.string(value); }
    bool binary(json::binary_t& value) { return dom_.binary(value); }
    bool start_object(std::size_t size) { return dom_.start_object(size); }
    bool key(json::string_t& value) { return dom_.key(value); }
    bool end_object() { return dom_.end_object(); }
    bool start_array(std::size_t size) { return dom_.start_array(size); }
    bool end_array() { return dom_.end_array(); }
    template <typename Exception>
    bool parse_error(std::size_t byte, const std::string& token, const Exception& e) {
      error_byte = byte;
      error = strip(e.what());
      return dom_.parse_error(byte, token, e);
    }

    std::size_t error_byte = 0;
    std::string error;

   private:
    nlohmann::detail::json_sax_dom_parser<json> dom_;
  };

  static std::string strip(std::string what) {
    // nlohmann prefixes "[json.exception.parse_error.101] parse error at line 3, column 5: " or
    // "[json.exception.out_of_range.406] number overflow parsing '1e400'".
    auto at = what.find("parse error");
    if (at != std::string::npos) return what.substr(at);
    at = what.find("] ");
    return what.rfind("[json.exception.", 0) == 0 && at != std::string::npos ? what.substr(at + 2)
                                                                             : what;
  }
  std::filesystem::path path_;
};

}  // namespace glovebake::importers
