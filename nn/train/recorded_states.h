// States recorded from the trained policy's own rollouts: the calibration set of the
// fixed-point scales and the inputs of the export's parity check (torch vs float engine vs
// fixed engine). File: "DOASTAT1", u32 count, then per state 2 × 120 little-endian f32
// (previous token, current token) and one byte, the ground-truth degeneracy label.
#pragma once

#include <string>
#include <vector>

#include "common/result.h"
#include "nn/engine/calibrate.h"

namespace doa::train {

struct RecordedState {
  nn::TokenPair observation;
  bool degenerate = false;
};

Status WriteRecordedStates(const std::string& path, const std::vector<RecordedState>& states);
Result<std::vector<RecordedState>> ReadRecordedStates(const std::string& path);

}  // namespace doa::train
