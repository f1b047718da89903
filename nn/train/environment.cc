#include "nn/train/environment.h"

#include <fmt/format.h>

#include <array>
#include <optional>

#include "nn/engine/normalize.h"
#include "nn/train/episode_route.h"
#include "sim/simulator.h"
#include "slam/fusion.h"
#include "slam/particle_filter.h"

namespace doa::train {

slam::FilterConfig SimulationFilterConfig(const sim::Scenario& scenario,
                                          const slam::FilterConfig& operating_point) {
  slam::FilterConfig config = operating_point;
  config.laser_mount = scenario.lidar.mount;
  config.keep_trajectory = false;
  return config;
}

struct Environment::Impl {
  EnvironmentOptions options;
  sim::Scenario scenario;
  slam::FilterConfig filter_config;
  double route_length_m = 0.0;

  std::unique_ptr<sim::Simulator> simulator;
  std::unique_ptr<slam::ParticleFilter> filter;
  sim::SimFrame frame;
  GroundTruth truth;                            // of the pending update
  std::array<Pose2D, nn::kParticles> a1_end{};  // truth.a1_end's poses
  bool pending_degenerate = false;
  bool has_previous_token = false;
  nn::TokenInput previous_token;
  nn::TokenPair observation;
  double previous_a = 0.0;
  int steps = 0;
  bool active = false;

  // Runs the simulator and the filter until an update is pending; false when the route ends.
  bool AdvanceToUpdate() {
    while (simulator->Next(frame)) {
      if (filter->AddReading(frame.scan, frame.odometry_pose)) {
        truth.true_pose = frame.true_pose;
        pending_degenerate = frame.degenerate;
        BuildObservation();
        return true;
      }
    }
    return false;
  }

  void BuildObservation() {
    const slam::UpdateRecord& update = filter->PendingUpdate();
    std::array<Pose2D, nn::kParticles> motion;
    std::array<Pose2D, nn::kParticles> matched;
    for (std::size_t i = 0; i < motion.size(); ++i) {
      motion[i] = update.particles[i].motion_pose;
      matched[i] = update.particles[i].matched_pose;
    }
    const nn::TokenInput current = nn::BuildToken(motion, matched, options.normalization);
    observation.current = current;
    observation.previous = has_previous_token ? previous_token : current;
    previous_token = current;
    has_previous_token = true;
  }
};

Environment::Environment(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Environment::~Environment() = default;

Result<std::unique_ptr<Environment>> Environment::Create(const EnvironmentOptions& options) {
  if (Status s = ValidateRewardConfig(options.reward); !s.ok()) return s.error();
  if (options.episode_steps < 1) {
    return Error{fmt::format("episode_steps must be >= 1 (got {})", options.episode_steps)};
  }
  if (Status s = nn::ValidateNormalization(options.normalization); !s.ok()) return s.error();
  Result<sim::Scenario> scenario = sim::LoadScenario(options.scenario);
  if (!scenario) return scenario.error();
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->scenario = std::move(*scenario);
  impl->filter_config = SimulationFilterConfig(impl->scenario, options.filter);
  impl->filter_config.particles = nn::kParticles;
  if (Status s = slam::ValidateFilterConfig(impl->filter_config); !s.ok()) {
    return Error{"training filter configuration: " + s.error().message};
  }
  impl->route_length_m = RoutePolylineLength(impl->scenario.route);
  return std::unique_ptr<Environment>(new Environment(std::move(impl)));
}

Status Environment::Reset(const EpisodeSpec& spec) {
  Impl& im = *impl_;
  im.active = false;
  sim::Scenario piece = im.scenario;
  Result<sim::RouteSpec> route = SliceRoute(im.scenario.route, spec.start_m, EpisodeLength_m());
  if (!route) return Error{im.scenario.name + ": " + route.error().message};
  piece.route = std::move(*route);
  Result<std::unique_ptr<sim::Simulator>> simulator = sim::Simulator::Create(piece, spec.sim_seed);
  if (!simulator) return Error{im.scenario.name + ": " + simulator.error().message};
  im.simulator = std::move(*simulator);
  Result<std::unique_ptr<slam::ParticleFilter>> filter =
      slam::ParticleFilter::Create(im.filter_config, spec.filter_seed);
  if (!filter) return filter.error();
  im.filter = std::move(*filter);
  im.has_previous_token = false;
  im.previous_a = 0.0;
  im.steps = 0;
  // The filter's frame is the odometry frame; the first frame ties it to the world.
  if (!im.simulator->Next(im.frame)) {
    return Error{im.scenario.name + ": the simulator produced no scan"};
  }
  im.truth.world_from_odom = Compose(im.frame.true_pose, Inverse(im.frame.odometry_pose));
  if (im.filter->AddReading(im.frame.scan, im.frame.odometry_pose)) {
    return Error{"the filter updated on its first reading"};
  }
  if (!im.AdvanceToUpdate()) {
    return Error{fmt::format("{}: the route piece from {:.2f} m ends before the first update",
                             im.scenario.name, spec.start_m)};
  }
  im.active = true;
  return Status::Ok();
}

const nn::TokenPair& Environment::Observation() const { return impl_->observation; }

StepResult Environment::Step(double a) {
  Impl& im = *impl_;
  StepResult result;
  if (!im.active) {
    result.done = true;
    return result;
  }
  const slam::UpdateRecord& update = im.filter->PendingUpdate();
  im.truth.a1_end = {};
  if (im.filter_config.fusion == slam::FusionMode::kDegenerateDirection &&
      update.particles.size() == im.a1_end.size()) {
    for (std::size_t i = 0; i < im.a1_end.size(); ++i) {
      im.a1_end[i] = slam::DirectionalFusedPose(1.0, update.particles[i], update.scan_information,
                                                im.filter_config.laser_mount.yaw_rad);
    }
    im.truth.a1_end = im.a1_end;
  }
  const slam::UpdateOutcome outcome = im.filter->CompleteUpdate(a);
  result.applied_a = outcome.degeneracy_factor;
  im.truth.degenerate = im.pending_degenerate;
  result.reward = ComputeReward(im.options.reward, update, outcome, outcome.degeneracy_factor,
                                im.previous_a, &im.truth);
  result.degenerate = im.pending_degenerate;
  result.resampled = outcome.resampled;
  result.neff = outcome.neff;
  result.fused_chosen = outcome.fused_chosen;
  im.previous_a = outcome.degeneracy_factor;
  ++im.steps;
  result.has_next_observation = im.AdvanceToUpdate();
  if (im.steps >= im.options.episode_steps || !result.has_next_observation) {
    im.active = false;
    result.done = true;
  }
  return result;
}

int Environment::steps() const { return impl_->steps; }
double Environment::route_length_m() const { return impl_->route_length_m; }
double Environment::EpisodeLength_m() const {
  return 1.25 * impl_->options.episode_steps * impl_->filter_config.linear_update_m + 1.0;
}
const sim::Scenario& Environment::scenario() const { return impl_->scenario; }
const EnvironmentOptions& Environment::options() const { return impl_->options; }

}  // namespace doa::train
