#include "capture/append_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cassert>
#include <cerrno>
#include <cstring>

#include "core/errors.h"

namespace glovebake {

bool AppendFile::create_new(const std::filesystem::path& path) {
  assert(fd_ < 0);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) {
    if (errno == EEXIST) return false;
    throw OutputError(path.string(), std::string("cannot create: ") + std::strerror(errno));
  }
  fd_ = fd;
  path_ = path;
  return true;
}

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendFile::append(std::string_view bytes) {
  assert(fd_ >= 0);
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      throw OutputError(path_.string(), std::string("cannot write: ") + std::strerror(errno));
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

void AppendFile::sync() {
  assert(fd_ >= 0);
  if (::fsync(fd_) != 0)
    throw OutputError(path_.string(), std::string("cannot sync: ") + std::strerror(errno));
}

void AppendFile::sync_directory() {
  const auto dir = path_.parent_path().empty() ? std::filesystem::path(".") : path_.parent_path();
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0)
    throw OutputError(dir.string(), std::string("cannot open folder: ") + std::strerror(errno));
  const int status = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  if (status != 0)
    throw OutputError(dir.string(), std::string("cannot sync folder: ") + std::strerror(saved));
}

void AppendFile::close() {
  if (fd_ < 0) return;
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0)
    throw OutputError(path_.string(), std::string("cannot close: ") + std::strerror(errno));
}

}  // namespace glovebake
