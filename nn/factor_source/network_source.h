// The `network` degeneracy source: the DOA agent behind the filter's DegeneracySource interface.
// Per update it normalises (p_u, p_z) of the 30 particles into a token (nn/engine/normalize.h),
// encodes it once, and runs the attention over (previous token, current token) to a ∈ (0, 1).
// The previous token's features are kept from the last update (they are identical to a fresh
// encode because each token is normalised by its own update); on the first update after
// construction or Reset() the current token stands in for the previous one.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.h"
#include "nn/engine/fixed_engine.h"
#include "nn/engine/float_engine.h"
#include "nn/engine/network_weights.h"
#include "nn/engine/normalize.h"
#include "slam/degeneracy_source.h"

namespace doa::nn {

enum class EngineKind { kFloat, kFixed };

// "float" or "fixed"; the error names the accepted values.
Result<EngineKind> ParseEngineKind(std::string_view text);

struct NetworkSourceOptions {
  std::string weights_path;
  EngineKind engine = EngineKind::kFloat;
  KernelKind kernel = KernelKind::kOptimized;
};

// The network's input is 30 particles: any other count is a configuration error.
Status CheckNetworkParticleCount(std::size_t particles);

class NetworkSource final : public slam::DegeneracySource {
 public:
  static Result<std::unique_ptr<NetworkSource>> Create(const NetworkSourceOptions& options);
  // From weights already in memory (tests, the trainer's evaluation); fixed needs calibration.
  static Result<std::unique_ptr<NetworkSource>> FromWeights(const NetworkWeights& weights,
                                                            EngineKind engine, KernelKind kernel);
  ~NetworkSource() override;

  // No allocation. An update without exactly 30 particles gets a = 0 and is counted.
  double FactorFor(const slam::UpdateRecord& update) override;
  std::string_view Name() const override;
  void Reset() override { has_previous_ = false; }

  EngineKind engine() const { return engine_; }
  std::uint64_t wrong_particle_count_updates() const { return wrong_particle_count_updates_; }

 private:
  NetworkSource(EngineKind engine, const InputNormalization& normalization);

  EngineKind engine_;
  InputNormalization normalization_;
  std::unique_ptr<FloatEngine> float_engine_;
  std::unique_ptr<FixedEngine> fixed_engine_;
  bool has_previous_ = false;
  FloatTokenFeatures float_previous_;
  FixedTokenFeatures fixed_previous_;
  std::uint64_t wrong_particle_count_updates_ = 0;
};

// doa-offline's --doa entries: "network" (float engine) and "network-fixed" (fixed point), both
// reading DegeneracySourceOptions::weights_path.
std::vector<slam::DegeneracySourceEntry> NetworkDegeneracySources();

}  // namespace doa::nn
