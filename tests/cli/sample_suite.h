#pragma once
// The end-to-end suites' shared fixture: the sample hand calibrated once per suite
// (calibrated_sample: DIR/s and DIR/model.json) in a folder removed after the suite.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/cli/run_glovebake.h"
#include "tests/temp_dir.h"

namespace glovebake::testing {

class CalibratedSampleSuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const Invocation data = calibrated_sample(dir_->path());
    ASSERT_EQ(data.exit_code, 0) << data.output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  /// A file of the sample (DIR/s/name), and a path quoted for the shell.
  static std::filesystem::path s(const std::string& name) { return *dir_ / "s" / name; }
  static std::string q(const std::filesystem::path& path) { return shell_quoted(path); }

  inline static TempDir* dir_ = nullptr;  // the suite's folder
};

}  // namespace glovebake::testing
