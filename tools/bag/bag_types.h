// Plain data types of the ROS1 bag reader (format 2.0).
#pragma once

#include <cstdint>
#include <string>

namespace balins::bag {

// ROS time: seconds and nanoseconds since the epoch of the recording clock.
struct Time {
  std::uint32_t sec = 0;
  std::uint32_t nsec = 0;

  std::uint64_t toNsec() const { return static_cast<std::uint64_t>(sec) * 1000000000ull + nsec; }
  double toSec() const { return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec); }
  friend bool operator<(const Time& a, const Time& b) { return a.toNsec() < b.toNsec(); }
  friend bool operator==(const Time& a, const Time& b) { return a.toNsec() == b.toNsec(); }
};

// One connection record: a publisher of `type` on `topic`. Several
// connections may share a topic (for example /tf from many nodes).
struct Connection {
  std::uint32_t id = 0;
  std::string topic;
  std::string type;                // e.g. "sensor_msgs/Imu"
  std::string md5sum;              // 32 hex digits of the definition's md5
  std::string message_definition;  // full text, nested types included
  std::string callerid;            // publishing node, may be empty
  bool latching = false;
};

// One message as the reader returns it. `data` points into the reader's
// chunk cache and stays valid until the next call to MessageStream::next().
struct BagMessage {
  const Connection* connection = nullptr;
  Time time;  // the record's (receive) time, which orders the iteration
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

// Per-topic summary from the chunk-info records (no chunk is decompressed).
struct TopicInfo {
  std::string topic;
  std::string type;
  std::string md5sum;
  std::uint64_t message_count = 0;
  std::size_t connection_count = 0;
};

// The earliest and latest record time of one topic's messages.
struct TimeRange {
  Time start;
  Time end;
};

// One chunk as its record header describes it.
struct ChunkSummary {
  std::uint64_t position = 0;      // byte offset of the chunk record in the file
  std::string compression;         // "none", "bz2" or "lz4"
  std::uint32_t stored_size = 0;   // bytes in the file
  std::uint32_t uncompressed_size = 0;
  Time start_time;
  Time end_time;
  std::uint64_t message_count = 0;
};

}  // namespace balins::bag
