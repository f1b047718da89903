// Activation scales for the fixed-point engine, from the float reference on sample inputs (the
// golden generator's random clouds, or the trainer's recorded states): for every Activation,
// s = headroom · max|value| / 32767, so inputs up to `headroom` times the largest seen still fit.
#pragma once

#include <array>
#include <span>

#include "nn/doa_network.h"
#include "nn/engine/network_weights.h"

namespace doa::nn {

struct TokenPair {
  TokenInput current;
  TokenInput previous;
};

inline constexpr float kDefaultCalibrationHeadroom = 2.0F;

// Raises (*max_abs)[a] to the largest |value| activation a takes in the float reference on
// `sample` — what the calibration measures, and what a parity check compares against the scales.
void TrackActivationMaxAbs(const NetworkWeights& weights, const TokenPair& sample,
                           std::array<float, kActivationCount>* max_abs);

// Writes weights->metadata.activation_scales. An activation that is zero on every sample (a
// dead ReLU layer) gets scale 1/32767 so the file stays valid.
void CalibrateActivationScales(std::span<const TokenPair> samples, NetworkWeights* weights,
                               float headroom = kDefaultCalibrationHeadroom);

}  // namespace doa::nn
