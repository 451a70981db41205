#pragma once
// The public test files in tests/data (see tests/data/SOURCES.md). A missing file throws
// naming it, so a test fails with that message instead of indexing into an empty buffer.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace glovebake::testing {

/// tests/data/<relative>; throws std::runtime_error when the file is not there.
inline std::filesystem::path test_data(const std::string& relative) {
  const std::filesystem::path path = std::filesystem::path(GLOVEBAKE_TEST_DATA) / relative;
  if (!std::filesystem::is_regular_file(path)) {
    throw std::runtime_error("test data file missing: " + path.string() +
                             " (tests/data is part of the repository; see tests/data/SOURCES.md)");
  }
  return path;
}

/// The bytes of tests/data/<relative>; throws when the file is missing or unreadable.
inline std::vector<std::uint8_t> test_data_bytes(const std::string& relative) {
  const std::filesystem::path path = test_data(relative);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open test data " + path.string());
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad() || bytes.empty()) throw std::runtime_error("cannot read test data " + path.string());
  return bytes;
}

}  // namespace glovebake::testing
