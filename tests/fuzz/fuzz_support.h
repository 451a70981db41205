#pragma once
// Shared by the libFuzzer targets (tests/fuzz/fuzz_*.cpp).
//
// Scratch: for the readers that take a path, one scratch folder per process, in
// /dev/shm when there is one (no disk writes per input), else the temp folder; each input is
// written to one file in it, truncated and rewritten for every input, and the folder is removed
// when the process exits normally. A folder left by a crash is named after the process id.
//
// Files the readers resolve beside the input (a hand's reference markers, an OBJ's mtllib) come
// from tests/fuzz/fixtures/<set>/, copied into the scratch folder once.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#ifndef GLOVEBAKE_FUZZ_FIXTURES
#error "GLOVEBAKE_FUZZ_FIXTURES (tests/fuzz/fixtures) is defined by tests/fuzz/CMakeLists.txt"
#endif

namespace glovebake::fuzz {

/// An invariant of what a reader returned (the header's promises): a finding when it fails, so
/// it aborts (libFuzzer saves the input) instead of throwing.
#define GLOVEBAKE_FUZZ_CHECK(condition)                                                      \
  do {                                                                                       \
    if (!(condition)) {                                                                      \
      std::fprintf(stderr, "%s:%d: invariant failed: %s\n", __FILE__, __LINE__, #condition); \
      std::abort();                                                                          \
    }                                                                                        \
  } while (0)

/// Called with each InputError: silent, unless GLOVEBAKE_FUZZ_VERBOSE is set (to see why the
/// seeds or a corpus are refused, e.g. `GLOVEBAKE_FUZZ_VERBOSE=1 fuzz_read_trc corpus/read_trc/*`).
inline void refused(const std::exception& error) {
  static const bool verbose = std::getenv("GLOVEBAKE_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "InputError: %s\n", error.what());
}

class Scratch {
 public:
  /// `name`: the target's name (for the folder); `fixtures`: a folder of tests/fuzz/fixtures
  /// to copy in, or empty for none.
  Scratch(const std::string& name, const std::string& fixtures = {}) {
    std::error_code error;
    const std::filesystem::path shm = "/dev/shm";
    const std::filesystem::path base =
        std::filesystem::is_directory(shm, error) && ::access(shm.c_str(), W_OK) == 0
            ? shm
            : std::filesystem::temp_directory_path();
    dir_ = base / ("glovebake-fuzz-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_, error);
    std::filesystem::create_directories(dir_);
    if (!fixtures.empty()) {
      std::filesystem::copy(std::filesystem::path(GLOVEBAKE_FUZZ_FIXTURES) / fixtures, dir_,
                            std::filesystem::copy_options::recursive);
    }
  }
  ~Scratch() {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;

  const std::filesystem::path& dir() const { return dir_; }

  /// Writes the input to <dir>/<file> (truncating) and returns that path.
  std::filesystem::path write(const std::string& file, const std::uint8_t* data,
                              std::size_t size) const {
    std::filesystem::path path = dir_ / file;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    return path;
  }

 private:
  std::filesystem::path dir_;
};

}  // namespace glovebake::fuzz
