// The replay folder's m10p.index (docs/replay-format.md): a `#` header line, then one line per
// packet `offset_bytes stamp_ns` — the packet's first byte in m10p.bin and the time its last
// byte arrived. Offsets strictly increase, stamps never decrease.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.h"
#include "drivers/m10p/m10p_stream_writer.h"

namespace doa::m10p {

std::string FormatM10pIndex(std::span<const PacketRecord> records);
Status WriteM10pIndexFile(const std::string& path, std::span<const PacketRecord> records);

// Parses an index; a malformed line, a non-increasing offset or a decreasing stamp is an error
// `source:line: ...`.
Result<std::vector<PacketRecord>> ParseM10pIndex(std::string_view text,
                                                 std::string_view source_name);
Result<std::vector<PacketRecord>> ReadM10pIndexFile(const std::string& path);

}  // namespace doa::m10p
