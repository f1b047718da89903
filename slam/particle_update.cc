// One update of the particle filter, stage by stage in the order they run (slam/particle_filter.h
// says when an update happens and how it is split between AddReading and CompleteUpdate).
#include <algorithm>
#include <cmath>
#include <limits>

#include "common/monotonic_clock.h"
#include "slam/fusion.h"
#include "slam/motion_model.h"
#include "slam/particle_filter_impl.h"
#include "slam/resampling.h"

namespace doa::slam {

bool ParticleFilter::Impl::AddReading(const LaserScan& scan, const Pose2D& odometry) {
  if (has_pending) Complete(0.0);  // the caller skipped CompleteUpdate: behave as GMapping
  const std::int64_t stamp = scan.first_stamp_ns;
  if (stats.readings > 0 && stamp < last_stamp_ns) ++stats.stamps_backwards;
  last_stamp_ns = stamp;
  ++stats.readings;
  bool force_update = false;
  if (!initialised) {
    Initialise(scan, odometry);
    if (!resuming) {
      if (config.keep_trajectory) readings.push_back({stamp, odometry, 0});
      return false;
    }
    // Resumed: this reading is matched against the saved map (no motion since the start).
    resuming = false;
    force_update = true;
  }
  if (!Trigger(stamp, odometry, force_update)) return false;
  PrepareBeams(scan);
  const double prior_neff = NormaliseLogWeights(
      [&] {
        for (std::size_t i = 0; i < particles.size(); ++i) {
          published.log_weights[i] = particles[i].weight;
        }
        return std::span<const double>(published.log_weights);
      }(),
      config.ogain, published.prior_weights);
  Match();
  Publish(stamp, odometry, prior_neff);
  return true;
}

void ParticleFilter::Impl::Initialise(const LaserScan& scan, const Pose2D& odometry) {
  // GMapping starts every particle at the initial pose (slam_gmapping: the first odometry pose)
  // and registers the first scan; all particles share that one map. A resumed filter starts
  // at the saved pose on the saved map (particle 0's) and matches this scan instead.
  const Pose2D start = resuming ? resume_pose : odometry;
  for (Particle& p : particles) {
    p.pose = start;
    p.weight = 0.0;
    p.weight_sum = 0.0;
  }
  limits = ResolveRangeLimits(config, scan);
  PrepareRegistrationBeams(scan, limits, config.no_return_clears, config.beams.thin_rays,
                           config.delta_m, registration_beams);
  OccupancyGrid& first = *particles[0].map;
  if (!resuming) RegisterScan(first, registration_beams, Compose(odometry, config.laser_mount));
  for (std::size_t i = 0; i < particles.size(); ++i) {
    if (i > 0) *particles[i].map = first;
    particles[i].node = tree.Add(nullptr, start, 0);
  }
  registration_odometry.push_back(odometry);
  registrations = 1;
  last_odometry = odometry;
  last_update_stamp_ns = scan.first_stamp_ns;
  initialised = true;
}

bool ParticleFilter::Impl::Trigger(std::int64_t stamp, const Pose2D& odometry, bool force_update) {
  // Motion model on every reading (GMapping's drawFromMotion).
  for (Particle& p : particles) {
    p.pose = SampleMotion(p.pose, last_odometry, odometry, config.motion, p.rng);
  }
  const double dx = odometry.x_m - last_odometry.x_m;
  const double dy = odometry.y_m - last_odometry.y_m;
  linear_distance_m += std::sqrt(dx * dx + dy * dy);
  angular_distance_rad += std::abs(NormalizeAngleRad(odometry.yaw_rad - last_odometry.yaw_rad));
  last_odometry = odometry;
  if (config.keep_trajectory) readings.push_back({stamp, odometry, registrations - 1});

  const bool temporal = config.temporal_update_s > 0.0 &&
                        NsToSeconds(stamp - last_update_stamp_ns) > config.temporal_update_s;
  return force_update || linear_distance_m >= config.linear_update_m ||
         angular_distance_rad >= config.angular_update_rad || temporal;
}

void ParticleFilter::Impl::PrepareBeams(const LaserScan& scan) {
  limits = ResolveRangeLimits(config, scan);
  SelectBeams(scan, limits, config, selection_scratch, selected);
  if (!config.beams.likelihood_on_match_beams) {
    PrepareMatchBeams(scan, limits, config.delta_m, config.matcher.free_cell_ratio,
                      config.matcher.lskip + 1, likelihood_beams);
  }
  PrepareRegistrationBeams(scan, limits, config.no_return_clears, config.beams.thin_rays,
                           config.delta_m, registration_beams);
}

void ParticleFilter::Impl::Match() {
  for (std::size_t i = 0; i < particles.size(); ++i) {
    published.records[i].motion_pose = particles[i].pose;
  }
  const BeamSet& match_beams = selected.match;
  auto task = [this, &match_beams](std::size_t i) {
    ParticleRecord& r = published.records[i];
    Particle& p = particles[i];
    const OccupancyGrid& map = *p.map;
    Pose2D matched;
    int evaluations = 0;
    const double score = matcher.OptimizeCoarseToFine(
        map, selected.coarse, match_beams,
        config.beams.coarse_stride > 1 ? config.beams.coarse_refinements : 0, r.motion_pose,
        matched, &evaluations, &p.window_cache);
    r.match_evaluations = static_cast<std::uint32_t>(evaluations);
    // GMapping: a match not above minimumScore keeps the odometry (motion-model) pose.
    r.match_failed = !(score > config.matcher.minimum_score);
    r.matched_pose = r.match_failed ? r.motion_pose : matched;
    r.match_score = r.match_failed ? matcher.Score(map, match_beams, r.matched_pose) : score;
    if (config.matcher.compute_hessian) {
      r.match_hessian = matcher.CostHessian(map, match_beams, r.matched_pose);
    }
  };
  pool.Run(particles.size(), task);
}

void ParticleFilter::Impl::Publish(std::int64_t stamp, const Pose2D& odometry, double prior_neff) {
  for (const ParticleRecord& r : published.records) stats.match_evaluations += r.match_evaluations;
  const CloudCentroids centroids = ComputeCentroids(published.records);
  pending.stamp_ns = stamp;
  pending.update_index = stats.updates;
  pending.reading_index = stats.readings - 1;
  pending.odometry_pose = odometry;
  pending.particles = published.records;
  pending.prior_weights = published.prior_weights;
  pending.prior_neff = prior_neff;
  pending.g_u = centroids.g_u;
  pending.g_z = centroids.g_z;
  pending.beams_used = selected.match.count;
  pending.scan_information = selected.information;
  has_pending = true;
}

UpdateOutcome ParticleFilter::Impl::Complete(double a) {
  has_pending = false;
  if (!std::isfinite(a)) a = 0.0;
  a = std::clamp(a, 0.0, 1.0);
  const std::size_t n = particles.size();
  UpdateOutcome out;
  out.degeneracy_factor = a;
  out.g_c = pending.g_z;
  // The dead band (FilterConfig::fusion_factor_deadband, 0 = off): a ≤ d fuses nothing, a = 1
  // stays 1.
  const double d = config.fusion_factor_deadband;
  const double a_f = d > 0.0 ? std::max(0.0, (a - d) / (1.0 - d)) : a;
  out.fused_factor = a_f;

  Fuse(a_f, out);
  Weigh(a_f, out);
  // Selective resampling: only when Neff < threshold · N.
  const bool resample = out.neff < config.resample_threshold * static_cast<double>(n);
  if (resample) Resample();
  Register(resample);

  linear_distance_m = 0.0;
  angular_distance_rad = 0.0;
  last_update_stamp_ns = pending.stamp_ns;
  ++stats.updates;
  stats.neff_sum += out.neff;
  stats.fused_chosen += out.fused_chosen;
  best = BestIndex();
  out.resampled = resample;
  out.chosen_poses = published.chosen;
  out.fused_scores = published.fused_scores;
  out.weights = published.weights;
  out.best_particle = best;
  out.best_pose = particles[best].pose;
  return out;
}

void ParticleFilter::Impl::Fuse(double a, UpdateOutcome& out) {
  const std::size_t n = particles.size();
  const std::vector<ParticleRecord>& records = published.records;
  for (std::size_t i = 0; i < n; ++i) {
    published.chosen[i] = records[i].matched_pose;
    particles[i].chosen_score = records[i].match_score;
    published.fused_scores[i] = std::numeric_limits<double>::quiet_NaN();
  }
  if (!(a > 0.0)) return;  // a = 0: exactly GMapping, p_z is kept
  // Paper Section III: p_c = p_z shifted by g_c − g_z; each particle keeps p_c unless it
  // scores clearly worse than p_z (same score function, same beams; the tolerance τ is
  // FilterConfig::fusion_score_tolerance, why it is not 0 is said there).
  const CloudCentroids centroids{pending.g_u, pending.g_z};
  const bool directional = config.fusion == FusionMode::kDegenerateDirection;
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  if (!directional) {
    out.g_c =
        FusedCentroid(config.fusion, a, records, centroids, config.fusion_covariance_floor_m2);
    shift = out.g_c - centroids.g_z;
  }
  const double keep_ratio = 1.0 - config.fusion_score_tolerance;
  auto task = [&](std::size_t i) {
    const Pose2D candidate =
        directional
            ? DirectionalFusedPose(a, records[i], pending.scan_information,
                                   config.laser_mount.yaw_rad)
            : Pose2D{records[i].matched_pose.x_m + shift.x(),
                     records[i].matched_pose.y_m + shift.y(), records[i].matched_pose.yaw_rad};
    const double score = matcher.Score(*particles[i].map, selected.match, candidate);
    published.fused_scores[i] = score;
    const bool keep_fused = config.fusion_score_tolerance > 0.0
                                ? score >= keep_ratio * records[i].match_score
                                : score > records[i].match_score;
    if (keep_fused) {
      published.chosen[i] = candidate;
      particles[i].chosen_score = score;
    }
  };
  pool.Run(n, task);
  Eigen::Vector2d chosen_sum = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Pose2D& chosen = published.chosen[i];
    if (!(chosen == records[i].matched_pose)) ++out.fused_chosen;
    chosen_sum += Eigen::Vector2d(chosen.x_m, chosen.y_m);
  }
  if (directional) out.g_c = chosen_sum / static_cast<double>(n);
}

void ParticleFilter::Impl::Weigh(double a, UpdateOutcome& out) {
  const std::size_t n = particles.size();
  // The likelihood once per particle, at the pose it keeps (GMapping's likelihoodAndScore).
  const BeamSet& weight_beams =
      config.beams.likelihood_on_match_beams ? selected.match : likelihood_beams;
  auto task = [&](std::size_t i) {
    Particle& p = particles[i];
    p.likelihood = matcher.LikelihoodAndScore(*p.map, weight_beams, published.chosen[i]).likelihood;
  };
  pool.Run(n, task);

  // Weights (GMapping's scanMatch + updateTreeWeights): accumulate the likelihood, normalise;
  // tempered by (1 − a) (FilterConfig::temper_likelihood says why). a = 0 multiplies by 1.0.
  // In the directional form the scan gives up w of its information along its weak axis only,
  // and nothing across it, so the weights keep 1 − w (slam/fusion.h).
  const double given_up = config.fusion == FusionMode::kDegenerateDirection
                              ? WeakAxisWeight(a, pending.scan_information.weak_ratio)
                              : a;
  const double likelihood_power = config.temper_likelihood ? 1.0 - given_up : 1.0;
  double score_sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    Particle& p = particles[i];
    p.pose = published.chosen[i];
    const double log_likelihood = likelihood_power * p.likelihood;
    p.weight += log_likelihood;
    p.weight_sum += log_likelihood;
    published.log_weights[i] = p.weight;
    score_sum += p.chosen_score;
  }
  out.neff = NormaliseLogWeights(published.log_weights, config.ogain, published.weights);
  out.mean_score = score_sum / static_cast<double>(n);
}

void ParticleFilter::Impl::Resample() {
  const std::size_t n = particles.size();
  LowVarianceResample(published.weights, resample_rng.Uniform(), indices);
  for (std::size_t m = 0; m < n; ++m) {
    const Particle& src = particles[indices[m]];
    Carried& dst = resample_scratch[m];
    dst.pose = src.pose;
    dst.weight_sum = src.weight_sum;
    dst.node = src.node;
    TrajectoryTree::Retain(src.node);
    *dst.map = *src.map;
  }
  for (std::size_t m = 0; m < n; ++m) {
    Particle& p = particles[m];
    Carried& src = resample_scratch[m];
    tree.Release(p.node);
    p.pose = src.pose;
    p.weight_sum = src.weight_sum;
    p.node = src.node;
    p.weight = 0.0;
    p.map.swap(src.map);  // the old map becomes the slot's spare for the next resampling
  }
  std::fill(published.weights.begin(), published.weights.end(), 1.0 / static_cast<double>(n));
  ++stats.resamples;
}

void ParticleFilter::Impl::Register(bool resampled) {
  // Each particle writes the scan into its own map at its pose. Resampled copies of one parent
  // have the same pose and map, so the scan is written once and the result shared — identical
  // to writing it into each copy, without cloning the same tiles many times.
  const std::uint32_t registration = registrations;
  const std::size_t n = particles.size();
  for (std::size_t i = 0; i < n; ++i) {
    Particle& p = particles[i];
    TrajectoryNode* node = tree.Add(p.node, p.pose, registration);
    tree.Release(p.node);
    p.node = node;
    if (resampled && i > 0 && indices[i] == indices[i - 1]) {
      *p.map = *particles[i - 1].map;
      continue;
    }
    RegisterScan(*p.map, registration_beams, Compose(p.pose, config.laser_mount));
  }
  registration_odometry.push_back(pending.odometry_pose);
  ++registrations;
  if (config.keep_trajectory && !readings.empty()) readings.back().registration = registration;
}

std::size_t ParticleFilter::Impl::BestIndex() const {
  std::size_t best_index = 0;
  for (std::size_t i = 1; i < particles.size(); ++i) {
    if (particles[i].weight_sum > particles[best_index].weight_sum) best_index = i;
  }
  return best_index;
}

}  // namespace doa::slam
