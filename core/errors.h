#pragma once
// Errors raised by bad data. Caller mistakes are asserts; bad files or devices throw these.

#include <stdexcept>
#include <string>

namespace glovebake {

/// Bad data from a file or a device. `source` is the file path (or device), `place` says where
/// in it (e.g. "line 12", "frame 40", "byte 512", "/segments/3/parent"), `detail` what is wrong.
/// what() is "source:place: detail", the form the CLI prints after "glovebake: ".
class InputError : public std::runtime_error {
 public:
  InputError(std::string source, std::string place, std::string detail);

  const std::string& source() const { return source_; }
  const std::string& place() const { return place_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string source_;
  std::string place_;
  std::string detail_;
};

/// Settings that do not fit the data they apply to: an example name the model does not have,
/// fewer examples than an evaluation needs. The CLI reports it as a usage error (exit 2).
/// (std::invalid_argument and asserts are caller bugs.)
class SettingsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file could not be written (disk full, permissions, missing folder).
class OutputError : public std::runtime_error {
 public:
  OutputError(std::string path, std::string detail);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace glovebake
