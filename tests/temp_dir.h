#pragma once
// A fresh directory per test, removed afterwards, and small file helpers.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace glovebake::testing {

class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name =
        info ? std::string(info->test_suite_name()) + "." + info->name() : "glovebake";
    std::random_device random;
    path_ = std::filesystem::temp_directory_path() /
            ("glovebake-" + name + "-" + std::to_string(random()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

  std::filesystem::path write(const std::string& name, const std::string& contents) const {
    auto file = path_ / name;
    std::filesystem::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary) << contents;
    return file;
  }

 private:
  std::filesystem::path path_;
};

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Runs `statement`, expects an InputError whose message contains every fragment.
#define EXPECT_INPUT_ERROR(statement, ...)                                     \
  do {                                                                         \
    try {                                                                      \
      statement;                                                               \
      ADD_FAILURE() << "expected InputError from " #statement;                 \
    } catch (const ::glovebake::InputError& error) {                           \
      for (const char* fragment : {__VA_ARGS__}) {                             \
        EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) \
            << "message: " << error.what() << "\nmissing: " << fragment;       \
      }                                                                        \
    }                                                                          \
  } while (0)

}  // namespace glovebake::testing
