#include "slam/particle_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/monotonic_clock.h"
#include "slam/beam_selection.h"
#include "slam/fusion.h"
#include "slam/motion_model.h"
#include "slam/random.h"
#include "slam/resampling.h"
#include "slam/scan_information.h"
#include "slam/scan_matcher.h"
#include "slam/scan_registration.h"
#include "slam/trajectory_tree.h"
#include "slam/worker_pool.h"

namespace doa::slam {

namespace {

// Independent streams: particle slot i uses seed ⊕ (i + 1)·golden, resampling uses slot N.
std::uint64_t StreamSeed(std::uint64_t seed, std::size_t stream) {
  return seed ^ (0x9E3779B97F4A7C15ULL * (static_cast<std::uint64_t>(stream) + 1));
}

struct ReadingEntry {
  std::int64_t stamp_ns;
  Pose2D odometry;
  std::uint32_t registration;  // the last registration at or before this reading
};

}  // namespace

struct ParticleFilter::Impl {
  Impl(const FilterConfig& c, std::uint64_t seed)
      : config(c),
        matcher(c.matcher, c.laser_mount),
        pool(c.worker_threads),
        resample_rng(StreamSeed(seed, static_cast<std::size_t>(c.particles))) {
    const auto n = static_cast<std::size_t>(c.particles);
    particles.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      particles[i].rng.Seed(StreamSeed(seed, i));
      maps.push_back(std::make_unique<OccupancyGrid>(tiles, c.delta_m));
      scratch_maps.push_back(std::make_unique<OccupancyGrid>(tiles, c.delta_m));
    }
    records.resize(n);
    window_caches.resize(n);
    likelihoods.resize(n);
    prior_weights.assign(n, 1.0 / static_cast<double>(n));
    weights.assign(n, 1.0 / static_cast<double>(n));
    log_weights.resize(n);
    chosen.resize(n);
    chosen_scores.resize(n);
    fused_scores.resize(n);
    indices.resize(n);
    scratch_particles.resize(n);
  }

  ~Impl() {
    for (Particle& p : particles) tree.Release(p.node);
  }

  struct Particle {
    Pose2D pose;
    double weight = 0.0;      // log likelihood since the last resampling
    double weight_sum = 0.0;  // accumulated over the whole run (best-particle choice)
    TrajectoryNode* node = nullptr;
    RandomStream rng;
  };

  // The part of a particle that follows it through resampling (not its random stream).
  struct Carried {
    Pose2D pose;
    double weight_sum = 0.0;
    TrajectoryNode* node = nullptr;
  };

  void Initialise(const LaserScan& scan, const Pose2D& odometry);
  bool AddReading(const LaserScan& scan, const Pose2D& odometry);
  void MatchAll();
  UpdateOutcome Complete(double a);
  void Register(bool resampled);
  std::size_t BestIndex() const;

  FilterConfig config;
  ScanMatcher matcher;
  WorkerPool pool;
  TilePool tiles;
  TrajectoryTree tree;
  RandomStream resample_rng;

  std::vector<Particle> particles;
  std::vector<std::unique_ptr<OccupancyGrid>> maps;
  std::vector<std::unique_ptr<OccupancyGrid>> scratch_maps;
  std::vector<Carried> scratch_particles;

  // Per-update buffers, sized once.
  SelectedBeams selected;  // match + coarse sets and the scan's information
  BeamSelectionScratch selection_scratch;
  BeamSet likelihood_beams;  // every beam (lskip only) unless beams.likelihood_on_match_beams
  RegistrationBeams registration_beams;
  RangeLimits limits;
  std::vector<ParticleRecord> records;
  std::vector<WindowCache> window_caches;  // one per particle: matching may run in parallel
  std::vector<double> likelihoods;         // at the chosen pose
  std::vector<double> prior_weights;
  std::vector<double> weights;
  std::vector<double> log_weights;
  std::vector<Pose2D> chosen;
  std::vector<double> chosen_scores;
  std::vector<double> fused_scores;
  std::vector<std::uint32_t> indices;
  UpdateRecord pending;
  bool has_pending = false;

  // Reading bookkeeping.
  bool initialised = false;
  bool resuming = false;  // ResumeFrom: the first reading starts at resume_pose and updates
  Pose2D resume_pose;
  Pose2D last_odometry;
  std::int64_t last_stamp_ns = 0;
  std::int64_t last_update_stamp_ns = 0;
  double linear_distance_m = 0.0;
  double angular_distance_rad = 0.0;
  std::uint32_t registrations = 0;  // registrations done so far
  std::vector<ReadingEntry> readings;
  std::vector<Pose2D> registration_odometry;
  std::size_t best = 0;
  FilterStats stats;
};

void ParticleFilter::Impl::Initialise(const LaserScan& scan, const Pose2D& odometry) {
  // GMapping starts every particle at the initial pose (slam_gmapping: the first odometry pose)
  // and registers the first scan; all particles share that one map. A resumed filter starts
  // at the saved pose on the saved map (maps[0]) and matches this scan instead.
  const Pose2D start = resuming ? resume_pose : odometry;
  for (Particle& p : particles) {
    p.pose = start;
    p.weight = 0.0;
    p.weight_sum = 0.0;
  }
  limits = ResolveRangeLimits(config, scan);
  PrepareRegistrationBeams(scan, limits, config.no_return_clears, config.beams.thin_rays,
                           config.delta_m, registration_beams);
  if (!resuming) RegisterScan(*maps[0], registration_beams, Compose(odometry, config.laser_mount));
  for (std::size_t i = 0; i < particles.size(); ++i) {
    if (i > 0) *maps[i] = *maps[0];
    particles[i].node = tree.Add(nullptr, start, 0);
  }
  registration_odometry.push_back(odometry);
  registrations = 1;
  last_odometry = odometry;
  last_update_stamp_ns = scan.first_stamp_ns;
  initialised = true;
}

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
  if (!(force_update || linear_distance_m >= config.linear_update_m ||
        angular_distance_rad >= config.angular_update_rad || temporal)) {
    return false;
  }

  limits = ResolveRangeLimits(config, scan);
  SelectBeams(scan, limits, config, selection_scratch, selected);
  if (!config.beams.likelihood_on_match_beams) {
    PrepareMatchBeams(scan, limits, config.delta_m, config.matcher.free_cell_ratio,
                      config.matcher.lskip + 1, likelihood_beams);
  }
  PrepareRegistrationBeams(scan, limits, config.no_return_clears, config.beams.thin_rays,
                           config.delta_m, registration_beams);

  const double prior = NormaliseLogWeights(
      [&] {
        for (std::size_t i = 0; i < particles.size(); ++i) log_weights[i] = particles[i].weight;
        return std::span<const double>(log_weights);
      }(),
      config.ogain, prior_weights);

  for (std::size_t i = 0; i < particles.size(); ++i) records[i].motion_pose = particles[i].pose;
  MatchAll();

  for (const ParticleRecord& r : records) stats.match_evaluations += r.match_evaluations;
  const CloudCentroids centroids = ComputeCentroids(records);
  pending.stamp_ns = stamp;
  pending.update_index = stats.updates;
  pending.reading_index = stats.readings - 1;
  pending.odometry_pose = odometry;
  pending.particles = records;
  pending.prior_weights = prior_weights;
  pending.prior_neff = prior;
  pending.g_u = centroids.g_u;
  pending.g_z = centroids.g_z;
  pending.beams_used = selected.match.count;
  pending.scan_information = selected.information;
  has_pending = true;
  return true;
}

void ParticleFilter::Impl::MatchAll() {
  const BeamSet& match_beams = selected.match;
  auto task = [this, &match_beams](std::size_t i) {
    ParticleRecord& r = records[i];
    const OccupancyGrid& map = *maps[i];
    Pose2D matched;
    int evaluations = 0;
    const double score = matcher.OptimizeCoarseToFine(
        map, selected.coarse, match_beams,
        config.beams.coarse_stride > 1 ? config.beams.coarse_refinements : 0, r.motion_pose,
        matched, &evaluations, &window_caches[i]);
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

UpdateOutcome ParticleFilter::Impl::Complete(double a) {
  has_pending = false;
  if (!std::isfinite(a)) a = 0.0;
  a = std::clamp(a, 0.0, 1.0);
  const std::size_t n = particles.size();
  const CloudCentroids centroids{pending.g_u, pending.g_z};
  UpdateOutcome out;
  out.degeneracy_factor = a;
  out.g_c = centroids.g_z;

  for (std::size_t i = 0; i < n; ++i) {
    chosen[i] = records[i].matched_pose;
    chosen_scores[i] = records[i].match_score;
    fused_scores[i] = std::numeric_limits<double>::quiet_NaN();
  }
  if (a > 0.0) {
    // Paper Section III: p_c = p_z shifted by g_c − g_z; each particle keeps p_c unless it
    // scores clearly worse than p_z (same score function, same beams; the tolerance τ is
    // FilterConfig::fusion_score_tolerance, why it is not 0 is said there).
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
      const OccupancyGrid& map = *maps[i];
      const double score = matcher.Score(map, selected.match, candidate);
      fused_scores[i] = score;
      const bool keep_fused = config.fusion_score_tolerance > 0.0
                                  ? score >= keep_ratio * records[i].match_score
                                  : score > records[i].match_score;
      if (keep_fused) {
        chosen[i] = candidate;
        chosen_scores[i] = score;
      }
    };
    pool.Run(n, task);
    Eigen::Vector2d chosen_sum = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      if (!(chosen[i] == records[i].matched_pose)) ++out.fused_chosen;
      chosen_sum += Eigen::Vector2d(chosen[i].x_m, chosen[i].y_m);
    }
    if (directional) out.g_c = chosen_sum / static_cast<double>(n);
  }

  // The likelihood once per particle, at the pose it keeps (GMapping's likelihoodAndScore).
  const BeamSet& weight_beams =
      config.beams.likelihood_on_match_beams ? selected.match : likelihood_beams;
  auto weigh = [&](std::size_t i) {
    likelihoods[i] = matcher.LikelihoodAndScore(*maps[i], weight_beams, chosen[i]).likelihood;
  };
  pool.Run(n, weigh);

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
    p.pose = chosen[i];
    const double log_likelihood = likelihood_power * likelihoods[i];
    p.weight += log_likelihood;
    p.weight_sum += log_likelihood;
    log_weights[i] = p.weight;
    score_sum += chosen_scores[i];
  }
  out.neff = NormaliseLogWeights(log_weights, config.ogain, weights);
  out.mean_score = score_sum / static_cast<double>(n);

  // Selective resampling: only when Neff < threshold · N.
  const bool resample = out.neff < config.resample_threshold * static_cast<double>(n);
  if (resample) {
    LowVarianceResample(weights, resample_rng.Uniform(), indices);
    for (std::size_t m = 0; m < n; ++m) {
      const Particle& src = particles[indices[m]];
      scratch_particles[m] = {src.pose, src.weight_sum, src.node};
      TrajectoryTree::Retain(src.node);
      *scratch_maps[m] = *maps[indices[m]];
    }
    for (std::size_t m = 0; m < n; ++m) {
      Particle& p = particles[m];
      tree.Release(p.node);
      p.pose = scratch_particles[m].pose;
      p.weight_sum = scratch_particles[m].weight_sum;
      p.node = scratch_particles[m].node;
      p.weight = 0.0;
    }
    maps.swap(scratch_maps);
    std::fill(weights.begin(), weights.end(), 1.0 / static_cast<double>(n));
    ++stats.resamples;
  }
  Register(resample);

  linear_distance_m = 0.0;
  angular_distance_rad = 0.0;
  last_update_stamp_ns = pending.stamp_ns;
  ++stats.updates;
  stats.neff_sum += out.neff;
  stats.fused_chosen += out.fused_chosen;
  best = BestIndex();
  out.resampled = resample;
  out.chosen_poses = chosen;
  out.fused_scores = fused_scores;
  out.weights = weights;
  out.best_particle = best;
  out.best_pose = particles[best].pose;
  return out;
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
      *maps[i] = *maps[i - 1];
      continue;
    }
    RegisterScan(*maps[i], registration_beams, Compose(p.pose, config.laser_mount));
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

ParticleFilter::ParticleFilter(const FilterConfig& config, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(config, seed)) {}

ParticleFilter::~ParticleFilter() = default;

Result<std::unique_ptr<ParticleFilter>> ParticleFilter::Create(const FilterConfig& config,
                                                               std::uint64_t seed) {
  Status status = ValidateFilterConfig(config);
  if (!status.ok()) return status.error();
  return std::make_unique<ParticleFilter>(config, seed);
}

Status ParticleFilter::ResumeFrom(const OccupancyGrid& map, const Pose2D& map_pose) {
  Impl& im = *impl_;
  if (im.initialised || im.stats.readings > 0) {
    return Error{"ResumeFrom: the filter has already processed readings"};
  }
  int min_ix = 0;
  int min_iy = 0;
  int max_ix = 0;
  int max_iy = 0;
  if (!map.KnownBounds(min_ix, min_iy, max_ix, max_iy)) return Error{"ResumeFrom: empty map"};
  if (map.delta_m() != im.config.delta_m) {
    return Error{"ResumeFrom: the saved map's cells are " + std::to_string(map.delta_m()) +
                 " m, [slam] delta_m is " + std::to_string(im.config.delta_m)};
  }
  OccupancyGrid& target = *im.maps[0];
  target.EnsureWindow(
      OccupancyGrid::WindowCovering(target.window(), min_ix, min_iy, max_ix, max_iy));
  const TileWindow& window = map.window();
  for (int ty = window.min_ty; ty < window.min_ty + window.tiles_y; ++ty) {
    for (int tx = window.min_tx; tx < window.min_tx + window.tiles_x; ++tx) {
      const Tile* tile = map.TileAt(tx, ty);
      if (tile == nullptr) continue;
      for (int cy = 0; cy < kTileSize; ++cy) {
        for (int cx = 0; cx < kTileSize; ++cx) {
          const Cell& cell = tile->cells[static_cast<std::size_t>((cy << kTileShift) | cx)];
          if (cell.visits == 0) continue;
          target.SetCell((tx << kTileShift) | cx, (ty << kTileShift) | cy, cell);
        }
      }
    }
  }
  im.resuming = true;
  im.resume_pose = map_pose;
  return Status::Ok();
}

bool ParticleFilter::AddReading(const LaserScan& scan, const Pose2D& odometry_pose) {
  return impl_->AddReading(scan, odometry_pose);
}

bool ParticleFilter::HasPendingUpdate() const { return impl_->has_pending; }
const UpdateRecord& ParticleFilter::PendingUpdate() const { return impl_->pending; }
UpdateOutcome ParticleFilter::CompleteUpdate(double degeneracy_factor) {
  if (!impl_->has_pending) return UpdateOutcome{};
  return impl_->Complete(degeneracy_factor);
}

bool ParticleFilter::ProcessReading(const LaserScan& scan, const Pose2D& odometry_pose,
                                    DegeneracySource& source, double* factor_out) {
  if (!AddReading(scan, odometry_pose)) return false;
  const double a = source.FactorFor(PendingUpdate());
  const UpdateOutcome outcome = CompleteUpdate(a);
  if (factor_out != nullptr) *factor_out = outcome.degeneracy_factor;
  return true;
}

std::size_t ParticleFilter::ParticleCount() const { return impl_->particles.size(); }
std::size_t ParticleFilter::BestParticleIndex() const { return impl_->best; }

Pose2D ParticleFilter::ParticlePose(std::size_t particle) const {
  const Impl& im = *impl_;
  const TrajectoryNode* node = im.particles[particle].node;
  if (node == nullptr) return im.particles[particle].pose;
  // The pose at the last registration moved by the odometry since (consistent with the
  // trajectory; the sampled pose between updates carries motion noise).
  return Compose(node->pose,
                 Between(im.registration_odometry[node->registration], im.last_odometry));
}

Pose2D ParticleFilter::BestPose() const { return ParticlePose(BestParticleIndex()); }

const OccupancyGrid& ParticleFilter::ParticleMap(std::size_t particle) const {
  return *impl_->maps[particle];
}

Trajectory ParticleFilter::ParticleTrajectory(std::size_t particle) const {
  const Impl& im = *impl_;
  Trajectory trajectory;
  if (!im.config.keep_trajectory || im.readings.empty()) return trajectory;
  std::vector<Pose2D> at_registration(im.registrations);
  for (const TrajectoryNode* node = im.particles[particle].node; node != nullptr;
       node = node->parent) {
    at_registration[node->registration] = node->pose;
  }
  trajectory.reserve(im.readings.size());
  for (const ReadingEntry& r : im.readings) {
    const Pose2D pose = Compose(at_registration[r.registration],
                                Between(im.registration_odometry[r.registration], r.odometry));
    trajectory.push_back({NsToSeconds(r.stamp_ns), pose});
  }
  return trajectory;
}

FilterStats ParticleFilter::Stats() const {
  FilterStats s = impl_->stats;
  s.tiles_in_use = impl_->tiles.TilesInUse();
  s.tiles_allocated = impl_->tiles.TilesAllocated();
  return s;
}

const FilterConfig& ParticleFilter::config() const { return impl_->config; }

}  // namespace doa::slam
