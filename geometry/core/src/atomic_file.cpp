#include "tapeline/geometry/core/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace tapeline::geometry {

namespace fs = std::filesystem;

namespace {
// Writes all of `text` to `fd` and flushes it to disk; false with errno set on failure.
bool write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += std::size_t(n);
  }
  return ::fsync(fd) == 0;
}
}  // namespace

tl::expected<void, std::string> write_text_atomic(const std::string& path, const std::string& text) {
  const fs::path target(path);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const fs::path tmp = folder / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return tl::unexpected(path + ": cannot write (" + std::strerror(errno) + ")");
  const bool ok = write_all(fd, text);
  const int write_errno = errno;
  ::close(fd);
  if (!ok) {
    std::error_code ignore;
    fs::remove(tmp, ignore);
    return tl::unexpected(path + ": write failed (" + std::strerror(write_errno) + ")");
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return tl::unexpected(path + ": cannot move the written file into place (" + ec.message() + ")");
  }
  // The rename itself reaches the disk with the folder's entry.
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return {};
}

}  // namespace tapeline::geometry
