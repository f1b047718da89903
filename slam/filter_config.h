// Every number the particle filter uses, with slam_gmapping's defaults (GMAPPING-FACTS.md), and
// the free function that checks them. The seed is not part of the configuration: it is given to
// the filter's constructor so one configuration can be run with many seeds.
#pragma once

#include <cstdint>

#include "common/pose2d.h"
#include "common/result.h"

namespace doa::slam {

// How the fused cloud p_c is formed from p_u and p_z (paper Section III).
enum class FusionMode : std::uint8_t {
  // Eq. (12)'s solution: every p_z pose is translated by a·(g_u − g_z).
  kCentroidShift,
  // The covariance-weighted form: Σ_c⁻¹ = (1−a)Σ_z⁻¹ + aΣ_u⁻¹,
  // g_c = Σ_c((1−a)Σ_z⁻¹g_z + aΣ_u⁻¹g_u); every p_z pose is translated by g_c − g_z.
  kCovarianceWeighted,
  // Per particle, along the direction the scan constrains least only (slam/scan_information.h):
  // p_c = p_z + a·e·eᵀ(p_u − p_z), heading from p_z (slam/fusion.h says why).
  kDegenerateDirection,
};

struct MotionNoise {
  double srr = 0.1;  // translation noise from translation
  double srt = 0.2;  // rotation noise from translation
  double str = 0.1;  // translation noise from rotation
  double stt = 0.2;  // rotation noise from rotation
};

struct MatcherConfig {
  double sigma = 0.05;         // score: exp(−d²/sigma) per beam
  int kernel_size = 1;         // (2k+1)² cell search around each endpoint
  double lstep_m = 0.05;       // initial linear hill-climbing step
  double astep_rad = 0.05;     // initial angular hill-climbing step
  int iterations = 5;          // step halvings before the search may stop
  double lsigma = 0.075;       // likelihood: −d²/lsigma per matched beam
  int lskip = 0;               // GMapping's lskip: use every (lskip+1)-th beam
  double minimum_score = 0.0;  // a match not above this keeps the motion-model pose
  double free_cell_ratio = 1.4142135623730951;  // free-check distance back along the beam, cells
  // The free-cell check itself (GMapping's code computes the cell's offset through world2map of
  // a difference vector, which lands outside the map, so in practice its check always passes;
  // false reproduces that).
  bool free_cell_check = false;
  // Numerical Hessian of the matching cost at the match (for the `hessian` degeneracy rule);
  // costs 18 extra score evaluations per particle, so off unless a source needs it.
  bool compute_hessian = false;
  double hessian_step_m = 0.05;
  double hessian_step_rad = 0.01;
};

// Which beams each part of an update uses (slam/beam_selection.h). The defaults are GMapping's:
// every beam everywhere.
struct BeamSelectionConfig {
  // At most one matched beam per endpoint cell of this size (laser frame), m; 0: no dedupe.
  double one_per_cell_m = 0.0;
  // Cap on the matched beams after that, by normal-space sampling; 0: no cap.
  int match_beams = 0;
  // The hill climbing's first `coarse_refinements` step sizes use every coarse_stride-th
  // matched beam (1: no coarse phase).
  int coarse_stride = 1;
  int coarse_refinements = 2;
  // The likelihood (the weights) over the matched beams instead of every beam (lskip only).
  bool likelihood_on_match_beams = false;
  // Free space: trace each ray only from where the traced rays around it are more than a cell
  // apart, so a cell near the sensor is crossed once or twice per scan instead of once per beam;
  // hits are registered for every beam (slam/scan_registration.h).
  bool thin_rays = false;
};

struct FilterConfig {
  int particles = 30;
  double delta_m = 0.05;  // cell size
  // Maximum range used at all (≤ 0: the scan's max_range_m − 0.01 as slam_gmapping does) and
  // the maximum range used for map building and matching (≤ 0: equal to max_range_m).
  double max_range_m = 0.0;
  double max_urange_m = 0.0;
  // A no-return beam (kNoReturnRange) clears free space up to max_urange when true (GMapping's
  // "readings at max range register only free space"); ignored when false.
  bool no_return_clears = true;
  BeamSelectionConfig beams;

  double linear_update_m = 1.0;
  double angular_update_rad = 0.5;
  double temporal_update_s = -1.0;  // ≤ 0: off (slam_gmapping default)
  double resample_threshold = 0.5;  // resample when Neff < threshold · N
  double ogain = 3.0;               // weight normalisation gain 1/(ogain · N)

  MotionNoise motion;
  MatcherConfig matcher;
  Pose2D laser_mount;  // laser pose in the robot (odometry) frame

  FusionMode fusion = FusionMode::kCentroidShift;
  // Regularisation added to both sample covariances in kCovarianceWeighted, m² (particles can
  // collapse onto one pose after resampling, which would make Σ singular).
  double fusion_covariance_floor_m2 = 1e-4;
  // A particle keeps its fused pose p_c unless p_c scores more than this fraction below p_z:
  // score(p_c) ≥ (1 − τ)·score(p_z). The paper keeps "the best of p_z and p_c" (Section III);
  // with τ = 0 that is the strict comparison, which never keeps p_c in our corridors: there the
  // matcher slides back along the walls and p_z always outscores the odometry side by 2–4 %
  // (docs/training/fusion-acceptance.md). At a = 0 the fusion step is skipped, so GMapping's
  // behaviour does not depend on τ.
  double fusion_score_tolerance = 0.03;
  // The factor the fusion applies is a_f = max(0, (a − d)/(1 − d)) with d this dead band: a ≤ d
  // fuses nothing (exactly GMapping), a = 1 stays 1. A sigmoid policy cannot output 0, and at
  // small a the directional weight w = a/(a + (1 − a)·r) still pulls (slam/fusion.h). 0 (what
  // ships): a as given. Measured, not shipped: d = 0.3 with the shipped agent fixes the landmark
  // and junction scenes but loses the featureless corridor, whose hold rests on a ≈ 0.1–0.3 at
  // r ≈ 0; an agent retrained with it loses both (docs/experiments/2026-12-22-factor-deadband.md).
  double fusion_factor_deadband = 0.0;
  // The scan's log-likelihood enters the particle weights scaled by (1 − a): the fused pose
  // trusts the scan with information (1 − a)·Σ_z⁻¹ (the covariance-weighted form, Σ_c⁻¹ =
  // (1 − a)Σ_z⁻¹ + aΣ_u⁻¹), and a Gaussian likelihood with that information is the scan's
  // likelihood to the power (1 − a). Without it the weights undo the fusion in a featureless
  // corridor: there a particle ahead of the end of its own mapped walls loses likelihood while
  // one behind loses nothing, so resampling and the best-particle choice keep the slowest
  // particle (60 m corridor, oracle a = 0.99: ATE 22.8 m untempered, 4.0 m tempered;
  // slam/README.md "Tempered weights"). a = 0 scales by 1: GMapping unchanged.
  bool temper_likelihood = true;

  // Per-particle scan matching on a fixed pool of this many extra threads (0 = on the caller's
  // thread). Results are bit-identical for any value.
  int worker_threads = 0;
  // Keep the per-reading history needed for BestTrajectory(). The daemon may switch it off.
  bool keep_trajectory = true;
};

// Checks ranges; the error names the offending field, e.g. "matcher.sigma must be > 0 (got -1)".
Status ValidateFilterConfig(const FilterConfig& config);

}  // namespace doa::slam
