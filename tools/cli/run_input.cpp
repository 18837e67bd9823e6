#include "tools/cli/run_input.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace balins::cli {

namespace fs = std::filesystem;

namespace {

const char kNotYet[] = "; balins reads ROS1 bags and its dataset folders only (ROS2 bags / MCAP are not supported yet: "
                       "convert with `rosbags-convert` to a ROS1 bag)";

// The first bytes of a file ("" if it cannot be read).
std::string head(const fs::path& path, std::size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes(n, '\0');
  in.read(&bytes[0], static_cast<std::streamsize>(n));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  return bytes;
}

bool startsWith(const std::string& s, const char* prefix) { return s.compare(0, std::strlen(prefix), prefix) == 0; }

InputKind fileKind(const fs::path& path) {
  const std::string bytes = head(path, 16);
  if (startsWith(bytes, "#ROSBAG V2.0\n")) return InputKind::kRos1Bag;
  const std::string p = path.string();
  if (startsWith(bytes, "#ROSBAG")) {
    throw std::invalid_argument(p + ": a ROS1 bag of another format version ('" + bytes.substr(0, bytes.find('\n')) +
                                "'); balins reads version 2.0");
  }
  if (startsWith(bytes, "\x89MCAP")) throw std::invalid_argument(p + ": an MCAP file (ROS2)" + kNotYet);
  if (startsWith(bytes, "SQLite format 3")) throw std::invalid_argument(p + ": a SQLite file (ROS2 bag .db3)" + kNotYet);
  throw std::invalid_argument(p + ": neither a ROS1 bag (no '#ROSBAG V2.0' line at its start) nor a dataset folder");
}

InputKind folderKind(const fs::path& dir) {
  const std::string d = dir.string();
  if (fs::exists(dir / "sensors.yaml")) return InputKind::kDatasetFolder;
  if (fs::exists(dir / "metadata.yaml")) throw std::invalid_argument(d + ": a ROS2 bag folder (metadata.yaml)" + kNotYet);
  std::string seen;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".db3" || ext == ".mcap") throw std::invalid_argument(d + ": holds ROS2 bag files (" + ext + ")" + kNotYet);
    if (seen.size() < 200) seen += (seen.empty() ? "" : ", ") + entry.path().filename().string();
  }
  throw std::invalid_argument(d + ": not a dataset folder (no sensors.yaml; see docs/dataset_format.md); it holds: " +
                              (seen.empty() ? std::string("nothing") : seen));
}

}  // namespace

InputKind detectInput(const std::string& path) {
  const fs::path p(path);
  std::error_code ec;
  const fs::file_status st = fs::status(p, ec);
  if (ec || !fs::exists(st)) throw std::invalid_argument(path + ": no such file or folder");
  return fs::is_directory(st) ? folderKind(p) : fileKind(p);
}

}  // namespace balins::cli
