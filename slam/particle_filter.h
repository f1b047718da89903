// The Rao-Blackwellised particle filter: GMapping's algorithm (GMAPPING-FACTS.md) with the DOA
// paper's fusion step (Section III, eq. 12) between scan matching and the weights.
//
// Per reading: every particle is moved by the motion model. When the robot has travelled enough
// (or the first time), the reading triggers an update in two phases so that an agent can look at
// the state before choosing its action:
//   AddReading() == true  → scan matching has run; PendingUpdate() holds p_u, p_z and scores;
//   CompleteUpdate(a)     → fusion (a = 0 is exactly GMapping), weights, Neff, selective
//                           resampling, map registration.
// CompleteUpdate must be called before the next AddReading. ProcessReading does both with a
// DegeneracySource. The very first reading only registers the scan (nothing to match against).
//
// Deterministic for a seed, whatever worker_threads is. No exceptions, no logging; after
// warm-up the per-reading path does not allocate except for the trajectory history
// (amortised vector growth; FilterConfig::keep_trajectory = false removes it).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "common/laser_scan.h"
#include "common/pose2d.h"
#include "common/result.h"
#include "common/tum_trajectory.h"
#include "slam/degeneracy_source.h"
#include "slam/filter_config.h"
#include "slam/occupancy_grid.h"
#include "slam/update_record.h"

namespace doa::slam {

struct FilterStats {
  std::uint64_t readings = 0;
  std::uint64_t updates = 0;  // scan-matching updates (not counting the first registration)
  std::uint64_t resamples = 0;
  double neff_sum = 0.0;           // Σ Neff over updates (mean = neff_sum / updates)
  std::uint64_t fused_chosen = 0;  // particle-updates that took the fused pose
  std::size_t tiles_in_use = 0;
  std::size_t tiles_allocated = 0;
  std::uint64_t stamps_backwards = 0;   // readings stamped before the previous one
  std::uint64_t match_evaluations = 0;  // hill-climbing score evaluations, all particles
};

class ParticleFilter {
 public:
  // `config` must pass ValidateFilterConfig (Create checks it and returns the error).
  ParticleFilter(const FilterConfig& config, std::uint64_t seed);
  ~ParticleFilter();
  ParticleFilter(const ParticleFilter&) = delete;
  ParticleFilter& operator=(const ParticleFilter&) = delete;

  static Result<std::unique_ptr<ParticleFilter>> Create(const FilterConfig& config,
                                                        std::uint64_t seed);

  // Before the first reading: continue from a saved map instead of starting empty (a restarted
  // daemon). Every particle gets `map`'s known cells (copied: `map` may live in another tile
  // pool) and starts at `map_pose`, as a robot that stood still while it was down; the first
  // reading is then matched against that map (an update) instead of being registered blindly.
  // An error once a reading has been added or when `map` is empty.
  Status ResumeFrom(const OccupancyGrid& map, const Pose2D& map_pose);

  // Motion model on every reading. Returns true when this reading triggers an update (see top).
  // The reading's stamp is scan.first_stamp_ns; odometry_pose is the odometry at that stamp.
  bool AddReading(const LaserScan& scan, const Pose2D& odometry_pose);
  bool HasPendingUpdate() const;
  const UpdateRecord& PendingUpdate() const;
  // a is clamped to [0, 1]. Returns spans valid until the next reading.
  UpdateOutcome CompleteUpdate(double degeneracy_factor);
  // AddReading + (if triggered) CompleteUpdate(source.FactorFor(PendingUpdate())).
  // Returns true when an update happened; `factor_out` (optional) gets a.
  bool ProcessReading(const LaserScan& scan, const Pose2D& odometry_pose, DegeneracySource& source,
                      double* factor_out = nullptr);

  std::size_t ParticleCount() const;
  std::size_t BestParticleIndex() const;  // largest accumulated log weight sum
  Pose2D BestPose() const;
  Pose2D ParticlePose(std::size_t particle) const;
  const OccupancyGrid& ParticleMap(std::size_t particle) const;
  const OccupancyGrid& BestMap() const { return ParticleMap(BestParticleIndex()); }
  // One pose per reading along the particle's ancestry: the pose chosen at the last update at
  // or before the reading, moved by the odometry since. Empty when keep_trajectory is false.
  Trajectory ParticleTrajectory(std::size_t particle) const;
  Trajectory BestTrajectory() const { return ParticleTrajectory(BestParticleIndex()); }

  FilterStats Stats() const;
  const FilterConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace doa::slam
