#include "nn/factor_source/network_source.h"

#include <array>

#include "nn/engine/normalize.h"
#include "nn/engine/quantize.h"
#include "nn/weights/network_file.h"

namespace doa::nn {

Result<EngineKind> ParseEngineKind(std::string_view text) {
  if (text == "float") return EngineKind::kFloat;
  if (text == "fixed") return EngineKind::kFixed;
  return Error{"engine '" + std::string(text) + "' is not float or fixed"};
}

Status CheckNetworkParticleCount(std::size_t particles) {
  if (particles == kParticles) return Status::Ok();
  return Error{"the network degeneracy source needs " + std::to_string(kParticles) +
               " particles (its input layer is sized for them), the filter has " +
               std::to_string(particles)};
}

NetworkSource::NetworkSource(EngineKind engine, const InputNormalization& normalization)
    : engine_(engine), normalization_(normalization) {}

NetworkSource::~NetworkSource() = default;

Result<std::unique_ptr<NetworkSource>> NetworkSource::FromWeights(const NetworkWeights& weights,
                                                                  EngineKind engine,
                                                                  KernelKind kernel) {
  const InputNormalization normalization{weights.metadata.normalization_id,
                                         weights.metadata.input_scale_per_m};
  if (Status s = ValidateNormalization(normalization); !s.ok()) return s.error();
  std::unique_ptr<NetworkSource> source(new NetworkSource(engine, normalization));
  if (engine == EngineKind::kFloat) {
    source->float_engine_ = std::make_unique<FloatEngine>(weights, kernel);
  } else {
    Result<std::unique_ptr<QuantNetwork>> quant = QuantizeNetwork(weights);
    if (!quant) return quant.error();
    source->fixed_engine_ = std::make_unique<FixedEngine>(**quant, kernel);
  }
  return source;
}

Result<std::unique_ptr<NetworkSource>> NetworkSource::Create(const NetworkSourceOptions& options) {
  if (options.weights_path.empty()) {
    return Error{"the network degeneracy source needs a weights file (--weights FILE.doaw)"};
  }
  Result<std::unique_ptr<NetworkWeights>> weights = ReadNetworkFile(options.weights_path);
  if (!weights) return weights.error();
  Result<std::unique_ptr<NetworkSource>> source =
      FromWeights(**weights, options.engine, options.kernel);
  if (!source) return Error{source.error().message + " (in " + options.weights_path + ")"};
  return source;
}

std::string_view NetworkSource::Name() const {
  return engine_ == EngineKind::kFloat ? "network" : "network-fixed";
}

double NetworkSource::FactorFor(const slam::UpdateRecord& update) {
  if (update.particles.size() != kParticles) {
    ++wrong_particle_count_updates_;
    return 0.0;
  }
  std::array<Pose2D, kParticles> motion;
  std::array<Pose2D, kParticles> matched;
  for (std::size_t i = 0; i < kParticles; ++i) {
    motion[i] = update.particles[i].motion_pose;    // p_u
    matched[i] = update.particles[i].matched_pose;  // p_z
  }
  const TokenInput token = BuildToken(motion, matched, normalization_);
  double a = 0.0;
  if (float_engine_) {
    FloatTokenFeatures current;
    float_engine_->Encode(token, &current);
    a = static_cast<double>(
        float_engine_->Decide(current, has_previous_ ? float_previous_ : current));
    float_previous_ = current;
  } else {
    FixedTokenFeatures current;
    fixed_engine_->Encode(token, &current);
    a = static_cast<double>(
        fixed_engine_->Decide(current, has_previous_ ? fixed_previous_ : current));
    fixed_previous_ = current;
  }
  has_previous_ = true;
  return a;
}

std::vector<slam::DegeneracySourceEntry> NetworkDegeneracySources() {
  auto make = [](EngineKind engine) {
    return [engine](const slam::DegeneracySourceOptions& o)
               -> Result<std::unique_ptr<slam::DegeneracySource>> {
      Result<std::unique_ptr<NetworkSource>> source =
          NetworkSource::Create({o.weights_path, engine, KernelKind::kOptimized});
      if (!source) return source.error();
      return std::unique_ptr<slam::DegeneracySource>(std::move(*source));
    };
  };
  return {{"network", make(EngineKind::kFloat), false},
          {"network-fixed", make(EngineKind::kFixed), false}};
}

}  // namespace doa::nn
