#pragma once
// Write-then-rename, so a failed or interrupted write never leaves a partial output behind.

#include <filesystem>
#include <fstream>

namespace glovebake {

/// Opens "<path>.tmp-<pid>" beside `path`. commit() flushes, fsyncs and renames it over `path`;
/// destroying an uncommitted AtomicFile removes the temporary. Throws OutputError.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path, bool binary = false);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  void commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace glovebake
