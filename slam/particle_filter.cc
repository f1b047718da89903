// The particle filter's construction, its public calls, resuming from a saved map and the
// trajectory queries; the update itself is in particle_update.cc.
#include "slam/particle_filter.h"

#include <string>
#include <vector>

#include "common/monotonic_clock.h"
#include "slam/particle_filter_impl.h"

namespace doa::slam {

namespace {

// Independent streams: particle slot i uses seed ⊕ (i + 1)·golden, resampling uses slot N.
std::uint64_t StreamSeed(std::uint64_t seed, std::size_t stream) {
  return seed ^ (0x9E3779B97F4A7C15ULL * (static_cast<std::uint64_t>(stream) + 1));
}

}  // namespace

ParticleFilter::Impl::Impl(const FilterConfig& c, std::uint64_t seed)
    : config(c),
      matcher(c.matcher, c.laser_mount),
      pool(c.worker_threads),
      resample_rng(StreamSeed(seed, static_cast<std::size_t>(c.particles))) {
  const auto n = static_cast<std::size_t>(c.particles);
  particles.resize(n);
  resample_scratch.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    particles[i].rng.Seed(StreamSeed(seed, i));
    particles[i].map = std::make_unique<OccupancyGrid>(tiles, c.delta_m);
    resample_scratch[i].map = std::make_unique<OccupancyGrid>(tiles, c.delta_m);
  }
  indices.resize(n);
  published.records.resize(n);
  published.prior_weights.assign(n, 1.0 / static_cast<double>(n));
  published.chosen.resize(n);
  published.fused_scores.resize(n);
  published.weights.assign(n, 1.0 / static_cast<double>(n));
  published.log_weights.resize(n);
}

ParticleFilter::Impl::~Impl() {
  for (Particle& p : particles) tree.Release(p.node);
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
  OccupancyGrid& target = *im.particles[0].map;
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
  return *impl_->particles[particle].map;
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
  for (const Impl::ReadingEntry& r : im.readings) {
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
