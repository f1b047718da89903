// libFuzzer target: arbitrary text as a replay folder's m10p.index. What parses has strictly
// increasing offsets and non-decreasing stamps, and formats back to a text that parses the same.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "drivers/m10p/m10p_index.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto index = doa::m10p::ParseM10pIndex(text, "m10p.index");
  if (!index.ok()) return 0;
  for (std::size_t i = 1; i < index->size(); ++i) {
    if ((*index)[i].offset_bytes <= (*index)[i - 1].offset_bytes) std::abort();
    if ((*index)[i].stamp_ns < (*index)[i - 1].stamp_ns) std::abort();
  }
  const auto again = doa::m10p::ParseM10pIndex(doa::m10p::FormatM10pIndex(*index), "again");
  if (!again.ok() || again->size() != index->size()) std::abort();
  for (std::size_t i = 0; i < index->size(); ++i) {
    if ((*again)[i].offset_bytes != (*index)[i].offset_bytes ||
        (*again)[i].stamp_ns != (*index)[i].stamp_ns) {
      std::abort();
    }
  }
  return 0;
}
