// Export of a trained policy to the robot's weights files, with the engine parity check run on
// the exported files (issue 7): torch (double precision, the weights read back from the file)
// vs the float engine (reference and optimised kernels, budget 1e-5 on a) vs the fixed-point
// engine (budget 2e-3 on a), on states recorded from the policy's own rollouts. Writes
//   <name>.doaw       f32 tensors + fixed-point activation scales calibrated on those states
//                     (the fixed engine quantises it to int8 per channel on load, identically
//                     on every platform)
//   <name>-f16.doaw   the same network with f16 tensors (half the size), calibrated again
//   parity.txt        the parity report
// Fails (an error naming the file and the worst state) when a budget is exceeded.
#pragma once

#include <string>
#include <vector>

#include "common/result.h"
#include "nn/engine/normalize.h"
#include "nn/torch_model/doa_torch_model.h"
#include "nn/train/recorded_states.h"

namespace doa::train {

inline constexpr double kFloatParityBudget = 1e-5;
inline constexpr double kFixedParityBudget = 2e-3;

struct ParityResult {
  std::string file;
  std::size_t states = 0;
  double max_float_reference = 0.0;  // max |a_float − a_torch|, reference kernels
  double max_float_optimized = 0.0;  // optimised kernels
  double max_fixed = 0.0;            // max |a_fixed − a_torch|
  std::size_t worst_fixed_state = 0;
  bool ok = false;
};

// Reads `path` back and compares the engines with torch on `states`.
Result<ParityResult> CheckParity(const std::string& path, const std::vector<RecordedState>& states);

struct ExportResult {
  std::string float_path;
  std::string f16_path;
  ParityResult float_parity;
  ParityResult f16_parity;
};

// `normalization` must be the one the policy was trained with (the states were built with it).
Result<ExportResult> ExportPolicy(nn::DoaNetImpl& net, const std::vector<RecordedState>& states,
                                  const nn::InputNormalization& normalization,
                                  const std::string& out_dir,
                                  const std::string& name = "doa-agent");

std::string FormatParity(const ParityResult& parity);

}  // namespace doa::train
