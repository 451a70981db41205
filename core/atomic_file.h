#pragma once
// Write-then-rename, so a failed or interrupted write never leaves a partial output behind.

#include <filesystem>
#include <fstream>
#include <span>
#include <string>

namespace glovebake {

/// Opens "<path>.tmp-<pid>" beside `path`. commit() flushes, fsyncs and renames it over `path`;
/// destroying an uncommitted AtomicFile removes the temporary, and so does SIGINT / SIGTERM
/// once remove_temporaries_on_interrupt() is installed. Throws OutputError (check_output's
/// checks first: `path` must not be a folder or a device, its folder must exist).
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
  int slot_ = -1;  // in the interrupt handler's list of temporaries
  bool committed_ = false;
};

/// Checks, before any work, that `out` can be written as a new or replaced file: OutputError
/// (exit 4) when it is a folder, a device or anything but a regular file, when its folder does
/// not exist, or when it is one of `inputs` (never overwrite what is being read).
void check_output(const std::filesystem::path& out,
                  std::span<const std::filesystem::path> inputs = {});

/// Installs SIGINT / SIGTERM handlers that remove every AtomicFile temporary still open, print
/// the latest interrupt_message() line on stderr and end the process with the signal's default
/// action (the shell sees 130 / 143). Without them an interrupted write would leave its
/// temporary behind. Idempotent.
void remove_temporaries_on_interrupt();

/// What to say if interrupted now (e.g. "batch: 3 of 10 takes baked; run again to resume").
/// Thread-safe; the handler prints the last one set, after "glovebake: interrupted: ".
void set_interrupt_message(const std::string& line);

}  // namespace glovebake
