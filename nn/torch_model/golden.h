// The golden generator: the libtorch DOA network with seeded random weights (rounded to f16 so
// the committed file stays small), random particle clouds normalised by BuildToken, calibrated
// fixed-point scales, and torch's outputs computed in double precision. Writes
//   <dir>/golden.doaw        the weights (f16 tensors, activation scales in the header)
//   <dir>/golden_cases.txt   one case a line: a logit value, then previous[120], current[120]
// Deterministic for a seed (torch runs single-threaded). No torch types here, so callers need
// not compile libtorch's headers.
#pragma once

#include <cstdint>
#include <string>

#include "common/result.h"

namespace doa::nn {

struct GoldenOptions {
  std::uint64_t seed = 42;
  int cases = 32;                // golden cases written to the text file
  int calibration_samples = 64;  // separate random samples for the activation scales
  std::string output_dir = ".";
};

inline constexpr const char* kGoldenWeightsFile = "golden.doaw";
inline constexpr const char* kGoldenCasesFile = "golden_cases.txt";

Status GenerateGoldens(const GoldenOptions& options);

}  // namespace doa::nn
