// A connection record (op 7): its header names the connection id and topic;
// its data is itself a header, the one the publisher sent (type, md5sum,
// message_definition, callerid, latching).
#pragma once

#include <cstdint>
#include <string>

#include "tools/bag/bag_types.h"
#include "tools/bag/record_fields.h"

namespace balins::bag {

// data[0, size) is the record's data, at absolute offset data_offset (in the
// file, or in a chunk's uncompressed bytes as `where` says). Throws BagError
// naming the record for a missing or malformed field.
Connection connectionFromRecord(const RecordFields& header, const std::uint8_t* data, std::size_t size,
                                std::uint64_t data_offset, std::uint64_t record_offset, const std::string& where);

}  // namespace balins::bag
