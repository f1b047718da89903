// libFuzzer target: arbitrary text as a TUM trajectory. What parses formats back to a text that
// parses to as many poses.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/tum_trajectory.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto trajectory = doa::ParseTum(text, "fuzz.tum");
  if (!trajectory.ok()) return 0;
  const auto again = doa::ParseTum(doa::FormatTum(*trajectory), "again.tum");
  if (!again.ok() || again->size() != trajectory->size()) std::abort();
  return 0;
}
