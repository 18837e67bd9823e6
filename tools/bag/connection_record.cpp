#include "tools/bag/connection_record.h"

namespace balins::bag {

Connection connectionFromRecord(const RecordFields& header, const std::uint8_t* data, std::size_t size,
                                std::uint64_t data_offset, std::uint64_t record_offset, const std::string& where) {
  Connection c;
  c.id = header.u32("conn");
  c.topic = std::string(header.string("topic"));
  const RecordFields conn(data, size, data_offset, record_offset,
                          where + " (data of connection " + std::to_string(c.id) + ")");
  c.type = std::string(conn.string("type"));
  c.md5sum = std::string(conn.string("md5sum"));
  c.message_definition = std::string(conn.string("message_definition"));
  if (conn.has("callerid")) c.callerid = std::string(conn.string("callerid"));
  if (conn.has("latching")) c.latching = conn.string("latching") == "1";
  return c;
}

}  // namespace balins::bag
