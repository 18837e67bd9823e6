#include "tools/cli/line_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace balins::cli {
namespace {

[[noreturn]] void fail(const std::string& path, const char* what) {
  throw std::runtime_error(path + ": " + what + " (" + std::strerror(errno) + ")");
}

int openTruncated(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(path, "cannot open for writing");
  return fd;
}

// One write() for the whole buffer; the loop only continues after a short
// write (a full disk reports itself on the next call) or EINTR.
void writeAll(int fd, const char* data, std::size_t size, const std::string& path) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(path, "write failed");
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

}  // namespace

LineFile::LineFile(const std::string& path) : fd_(openTruncated(path)), path_(path) {}

LineFile::~LineFile() {
  if (fd_ >= 0) ::close(fd_);
}

LineFile::LineFile(LineFile&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), path_(std::move(other.path_)) {}

LineFile& LineFile::operator=(LineFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    path_ = std::move(other.path_);
  }
  return *this;
}

void LineFile::writeLine(std::string line) {
  if (fd_ < 0) throw std::runtime_error("LineFile: write to a file that is not open");
  line.push_back('\n');
  writeAll(fd_, line.data(), line.size(), path_);
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  const int fd = openTruncated(tmp);
  try {
    writeAll(fd, text.data(), text.size(), tmp);
  } catch (...) {
    ::close(fd);
    throw;
  }
  if (::close(fd) != 0) fail(tmp, "write failed");
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail(path, "cannot rename the temporary file to it");
}

}  // namespace balins::cli
