// Internal to the particle filter (slam/particle_filter.h): its state, shared by
// particle_filter.cc (construction, the public calls, resuming, the trajectory queries) and
// particle_update.cc (one update's stages, top to bottom).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "slam/beam_selection.h"
#include "slam/particle_filter.h"
#include "slam/random.h"
#include "slam/scan_matcher.h"
#include "slam/scan_registration.h"
#include "slam/trajectory_tree.h"
#include "slam/worker_pool.h"

namespace doa::slam {

struct ParticleFilter::Impl {
  Impl(const FilterConfig& c, std::uint64_t seed);
  ~Impl();

  // One particle. The first part follows it through resampling (Carried); its random stream and
  // the matcher's window cache stay with the slot, so that a slot draws the same stream whatever
  // was copied into it.
  struct Particle {
    Pose2D pose;
    double weight = 0.0;      // log likelihood since the last resampling
    double weight_sum = 0.0;  // accumulated over the whole run (best-particle choice)
    TrajectoryNode* node = nullptr;
    std::unique_ptr<OccupancyGrid> map;
    // This update, after the fusion: the score at the kept pose and the likelihood there.
    double chosen_score = 0.0;
    double likelihood = 0.0;
    RandomStream rng;
    WindowCache window_cache;  // matching may run on several threads: one per particle
  };

  // What resampling copies from a parent into a slot (the map into a spare grid, swapped in).
  struct Carried {
    Pose2D pose;
    double weight_sum = 0.0;
    TrajectoryNode* node = nullptr;
    std::unique_ptr<OccupancyGrid> map;
  };

  // Per-particle results the update publishes, kept as arrays because UpdateRecord and
  // UpdateOutcome hand them out as spans (the network reads them as such); index i is particle i.
  struct Published {
    std::vector<ParticleRecord> records;  // p_u, p_z and the match (UpdateRecord::particles)
    std::vector<double> prior_weights;    // before this update's likelihood
    std::vector<Pose2D> chosen;           // the better of p_z and p_c
    std::vector<double> fused_scores;     // score of p_c, NaN when a = 0
    std::vector<double> weights;          // normalised, after the likelihood
    std::vector<double> log_weights;      // NormaliseLogWeights' input
  };

  struct ReadingEntry {
    std::int64_t stamp_ns;
    Pose2D odometry;
    std::uint32_t registration;  // the last registration at or before this reading
  };

  // The update, in order (particle_update.cc). AddReading: Initialise (first reading), Trigger
  // (motion model, travel), PrepareBeams, Match, Publish. Complete: Fuse, Weigh, Resample,
  // Register.
  bool AddReading(const LaserScan& scan, const Pose2D& odometry);
  void Initialise(const LaserScan& scan, const Pose2D& odometry);
  bool Trigger(std::int64_t stamp, const Pose2D& odometry, bool force_update);
  void PrepareBeams(const LaserScan& scan);
  void Match();
  void Publish(std::int64_t stamp, const Pose2D& odometry, double prior_neff);
  UpdateOutcome Complete(double a);
  void Fuse(double a, UpdateOutcome& out);
  void Weigh(double a, UpdateOutcome& out);
  void Resample();
  void Register(bool resampled);
  std::size_t BestIndex() const;

  FilterConfig config;
  ScanMatcher matcher;
  WorkerPool pool;
  TilePool tiles;  // before every grid: the maps return their tiles when they go
  TrajectoryTree tree;
  RandomStream resample_rng;

  std::vector<Particle> particles;
  std::vector<Carried> resample_scratch;  // one per slot
  std::vector<std::uint32_t> indices;     // resampling: the parent of each slot
  Published published;

  // Per-update beam sets, sized once.
  SelectedBeams selected;  // match + coarse sets and the scan's information
  BeamSelectionScratch selection_scratch;
  BeamSet likelihood_beams;  // every beam (lskip only) unless beams.likelihood_on_match_beams
  RegistrationBeams registration_beams;
  RangeLimits limits;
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

}  // namespace doa::slam
