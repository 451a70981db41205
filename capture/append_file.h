#pragma once
// A new file written by appending, for recordings that must survive a crash: unlike
// AtomicFile, whatever was appended is in the file (the kernel's page cache) as soon as
// append() returns, so a killed process keeps it; sync() makes it survive a power loss too.

#include <filesystem>
#include <string_view>

namespace glovebake {

class AppendFile {
 public:
  /// Creates `path`, which must not exist (O_EXCL: never overwrites, also not in a race).
  /// Returns false when it exists; throws OutputError for any other failure.
  bool create_new(const std::filesystem::path& path);
  AppendFile() = default;
  ~AppendFile();
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;

  /// One write() for all of `bytes` (more only if the kernel writes short), so that a killed
  /// process leaves whole batches, except at most a torn last one. Throws OutputError.
  void append(std::string_view bytes);
  /// fsync. Throws OutputError.
  void sync();
  void close();

  /// fsync of the folder holding the file, so that its name survives a power loss too.
  void sync_directory();

  bool is_open() const { return fd_ >= 0; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

}  // namespace glovebake
