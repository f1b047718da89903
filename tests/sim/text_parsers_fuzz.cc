// libFuzzer target for the simulator's text inputs: world files, scenario TOML, labels.csv and
// factor.csv. The first byte picks the parser; every input must give a value or an error, never
// a crash, a sanitizer report or a hang.
#include <cstddef>
#include <cstdint>
#include <string>

#include "sim/labels_csv.h"
#include "sim/scenario.h"
#include "sim/world.h"
#include "tools/eval/detection_metric.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  switch (data[0] % 4) {
    case 0: {
      auto world = doa::sim::ParseWorld(text, "fuzz.world");
      if (world.ok()) static_cast<void>(world->ComputeBounds());
      break;
    }
    case 1:
      // Relative world paths resolve under a folder that does not exist: a load error.
      static_cast<void>(doa::sim::ParseScenario(text, "/nonexistent-fuzz/scenario.toml"));
      break;
    case 2:
      static_cast<void>(doa::sim::ParseLabelsCsv(text, "fuzz.csv"));
      break;
    default:
      static_cast<void>(doa::eval::ParseFactorCsv(text, "fuzz.csv"));
      break;
  }
  return 0;
}
