// Result files that survive an abrupt end of the process.
//
// A LineFile hands each complete line to the kernel in one write() call as
// soon as it is produced (no user-space buffer), so a reader, or the folder
// left behind by a process killed with SIGKILL, sees whole lines: the last
// line may be missing, it is not cut. (The data is in the page cache, not on
// disk: a power loss is not covered; nothing is fsync'ed.)
//
// Files written once at the end (summary, JSON) go through
// writeFileAtomically: a temporary file renamed over the target, so the
// target is either the old content or the whole new one.
#pragma once

#include <string>

namespace balins::cli {

class LineFile {
 public:
  LineFile() = default;
  // Creates or truncates path; throws std::runtime_error naming it.
  explicit LineFile(const std::string& path);
  ~LineFile();
  LineFile(LineFile&& other) noexcept;
  LineFile& operator=(LineFile&& other) noexcept;
  LineFile(const LineFile&) = delete;
  LineFile& operator=(const LineFile&) = delete;

  // Writes line + '\n'; line must not contain '\n'. Throws std::runtime_error
  // naming the file when the write fails (disk full, ...).
  void writeLine(std::string line);
  const std::string& path() const { return path_; }
  bool isOpen() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
  std::string path_;
};

// Writes text to path + ".tmp" and renames it to path. Throws
// std::runtime_error naming the file.
void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace balins::cli
