// libFuzzer target for the .doaw reader: any byte string must give a file or an error, never a
// crash, hang or sanitizer report. Each input is tried as is and with its CRCs repaired, so
// mutations reach the table and tensor checks behind the checksums.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "nn/engine/float_engine.h"
#include "nn/weights/doaw.h"
#include "nn/weights/network_file.h"
#include "tests/nn/doaw_crc_fixup.h"

namespace {

void Exercise(std::span<const std::uint8_t> bytes) {
  doa::Result<doa::nn::DoawFile> file = doa::nn::ParseDoaw(bytes);
  if (!file) return;
  doa::Result<std::vector<std::uint8_t>> again = doa::nn::SerializeDoaw(*file);
  if (!again) __builtin_trap();  // whatever the reader accepts, the writer must write
  doa::Result<std::unique_ptr<doa::nn::NetworkWeights>> weights = doa::nn::NetworkFromDoaw(*file);
  if (!weights) return;
  const doa::nn::FloatEngine engine(**weights, doa::nn::KernelKind::kOptimized);
  const doa::nn::TokenInput token;
  const float a = engine.Infer(token, token);
  if (!(a >= 0.0F && a <= 1.0F)) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  Exercise(bytes);
  std::vector<std::uint8_t> repaired(bytes.begin(), bytes.end());
  doa::nn::testing::FixDoawCrcs(&repaired);
  Exercise(repaired);
  return 0;
}
