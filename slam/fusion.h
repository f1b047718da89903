// The DOA paper's pose compensation (Section III): the scan-matched cloud p_z is translated
// toward the motion-model cloud p_u by an amount set by the degeneracy factor a.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string_view>

#include "slam/filter_config.h"
#include "slam/update_record.h"

namespace doa::slam {

struct CloudCentroids {
  Eigen::Vector2d g_u = Eigen::Vector2d::Zero();
  Eigen::Vector2d g_z = Eigen::Vector2d::Zero();
};
CloudCentroids ComputeCentroids(std::span<const ParticleRecord> particles);

// "centroid" | "covariance" | "directional" (the names of the config files and flags).
std::string_view FusionModeName(FusionMode mode);
std::optional<FusionMode> ParseFusionMode(std::string_view name);

// The fused centroid g_c. kCentroidShift: g_c = (1 − a)·g_z + a·g_u (eq. 12's solution).
// kCovarianceWeighted: Σ_c⁻¹ = (1−a)Σ_z⁻¹ + aΣ_u⁻¹, g_c = Σ_c((1−a)Σ_z⁻¹g_z + aΣ_u⁻¹g_u), with Σ
// the sample covariances of the (x, y) of each cloud plus covariance_floor_m2 · I.
// Every p_c pose is then p_z + (g_c − g_z), heading unchanged.
Eigen::Vector2d FusedCentroid(FusionMode mode, double a, std::span<const ParticleRecord> particles,
                              const CloudCentroids& centroids, double covariance_floor_m2);

// kDegenerateDirection's weight along the weak axis: the covariance-weighted form, Σ_c⁻¹ =
// (1−a)Σ_z⁻¹ + aΣ_u⁻¹, along e, with the scan's information there λ_min and the odometry's
// λ_max (the odometry over one update trusted as much as the scan in its best direction):
//   w = a·λ_max / (a·λ_max + (1−a)·λ_min) = a / (a + (1−a)·r),  r = λ_min/λ_max.
// w(0) = 0, w(1) = 1; for r = 1 (no direction weaker than another) w = a, the paper's pull.
double WeakAxisWeight(double a, double weak_ratio);

// kDegenerateDirection, one particle: p_c = p_z + w·e·eᵀ·(p_u − p_z) with e the scan's weak
// axis turned into the world by the laser's heading at p_z (laser_yaw_offset_rad = the mount's
// yaw) and w = WeakAxisWeight(a, r); the heading stays p_z's. a = 0 gives p_z, a = 1 takes the
// along-axis position from p_u and keeps the scan's across-axis position and heading.
Pose2D DirectionalFusedPose(double a, const ParticleRecord& particle,
                            const ScanInformation& scan_information, double laser_yaw_offset_rad);

}  // namespace doa::slam
