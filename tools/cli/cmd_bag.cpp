// `balins bag info FILE`: what is in a ROS1 bag (topics, types, counts,
// time range, each topic's time range, compression), read by balins' own
// reader, like `rosbag info`.
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <string>

#include "tools/bag/bag_reader.h"

namespace balins::cli {

namespace {

void printBagUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: balins bag info FILE\n\n"
               "Prints what a ROS1 bag (format 2.0) holds: topics, message types and md5 sums,\n"
               "message counts, time range, chunk compression (none, bz2, lz4) and size, and\n"
               "per topic the record times of its first and last message (s.ns, exact).\n"
               "Read without ROS by balins' own reader; only the index is read, no chunk is\n"
               "decompressed. A damaged bag gives an error with the byte offset and record.\n");
}

std::string humanSize(double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (bytes >= 1024.0 && u < 4) {
    bytes /= 1024.0;
    ++u;
  }
  char s[64];
  std::snprintf(s, sizeof s, "%.1f %s", bytes, units[u]);
  return s;
}

std::string formatTime(const bag::Time& t) {
  const std::time_t sec = static_cast<std::time_t>(t.sec);
  std::tm tm{};
  gmtime_r(&sec, &tm);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S", &tm);
  char s[128];
  std::snprintf(s, sizeof s, "%s.%06u UTC (%u.%09u)", date, t.nsec / 1000, t.sec, t.nsec);
  return s;
}

int bagInfo(const std::string& path) {
  const bag::BagReader bag(path);
  const auto topics = bag.topics();
  std::printf("path:         %s\n", bag.path().c_str());
  std::printf("version:      2.0\n");
  if (bag.messageCount() > 0) {
    const double duration = 1e-9 * static_cast<double>(bag.endTime().toNsec() - bag.startTime().toNsec());
    std::printf("duration:     %.6f s\n", duration);
    std::printf("start:        %s\n", formatTime(bag.startTime()).c_str());
    std::printf("end:          %s\n", formatTime(bag.endTime()).c_str());
  }
  std::printf("size:         %s (%llu bytes)\n", humanSize(static_cast<double>(bag.fileSize())).c_str(),
              static_cast<unsigned long long>(bag.fileSize()));
  std::printf("messages:     %llu\n", static_cast<unsigned long long>(bag.messageCount()));
  std::printf("index:        %s\n", bag.recovery().summary(bag.fileSize()).c_str());

  struct Compression {
    std::size_t chunks = 0;
    double stored = 0.0;
    double uncompressed = 0.0;
  };
  std::map<std::string, Compression> compression;
  double stored = 0.0, uncompressed = 0.0;
  for (const auto& c : bag.chunks()) {
    Compression& k = compression[c.compression];
    ++k.chunks;
    k.stored += c.stored_size;
    k.uncompressed += c.uncompressed_size;
    stored += c.stored_size;
    uncompressed += c.uncompressed_size;
  }
  if (compression.empty()) {
    std::printf("compression:  none [0 chunks]\n");
  }
  bool first = true;
  for (const auto& [name, k] : compression) {
    std::printf("%s%s [%zu/%zu chunks", first ? "compression:  " : "              ", name.c_str(), k.chunks,
                bag.chunks().size());
    if (name != "none" && k.uncompressed > 0) std::printf("; %.2f%%", 100.0 * k.stored / k.uncompressed);
    std::printf("]\n");
    first = false;
  }
  if (stored != uncompressed) {
    std::printf("uncompressed: %s\n", humanSize(uncompressed).c_str());
    std::printf("compressed:   %s\n", humanSize(stored).c_str());
  }

  std::map<std::string, std::string> types;  // type -> md5
  std::size_t type_width = 0, topic_width = 0, count_width = 1;
  for (const auto& t : topics) {
    types[t.type] = t.md5sum;
    type_width = std::max(type_width, t.type.size());
    topic_width = std::max(topic_width, t.topic.size());
    count_width = std::max(count_width, std::to_string(t.message_count).size());
  }
  first = true;
  for (const auto& [type, md5] : types) {
    std::printf("%s%-*s [%s]\n", first ? "types:        " : "              ", static_cast<int>(type_width),
                type.c_str(), md5.c_str());
    first = false;
  }
  first = true;
  for (const auto& t : topics) {
    std::printf("%s%-*s %*llu msg%s : %s", first ? "topics:       " : "              ", static_cast<int>(topic_width),
                t.topic.c_str(), static_cast<int>(count_width), static_cast<unsigned long long>(t.message_count),
                t.message_count == 1 ? " " : "s", t.type.c_str());
    if (t.connection_count > 1) std::printf(" (%zu connections)", t.connection_count);
    std::printf("\n");
    first = false;
  }
  // The record times (which order the bag) of each topic's first and last
  // message, to the nanosecond as stored, and the span between them.
  first = true;
  for (const auto& [topic, range] : bag.topicTimeRanges()) {
    const double span = 1e-9 * static_cast<double>(range.end.toNsec() - range.start.toNsec());
    std::printf("%s%-*s %u.%09u - %u.%09u (%.6f s)\n", first ? "topic times:  " : "              ",
                static_cast<int>(topic_width), topic.c_str(), range.start.sec, range.start.nsec, range.end.sec,
                range.end.nsec, span);
    first = false;
  }
  return 0;
}

}  // namespace

int cmdBag(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    printBagUsage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string sub = argv[1];
  if (sub == "info") {
    if (argc == 3 && (!std::strcmp(argv[2], "--help") || !std::strcmp(argv[2], "-h"))) {
      printBagUsage(stdout);
      return 0;
    }
    if (argc != 3) {
      std::fprintf(stderr, "balins bag info: expected exactly one FILE\n\n");
      printBagUsage(stderr);
      return 2;
    }
    return bagInfo(argv[2]);
  }
  std::fprintf(stderr, "balins bag: unknown subcommand '%s'\n\n", sub.c_str());
  printBagUsage(stderr);
  return 2;
}

}  // namespace balins::cli
