// The DOA paper's pose compensation (Section III): the scan-matched cloud p_z is translated
// toward the motion-model cloud p_u by an amount set by the degeneracy factor a.
#pragma once

#include <Eigen/Core>
#include <span>

#include "slam/filter_config.h"
#include "slam/update_record.h"

namespace doa::slam {

struct CloudCentroids {
  Eigen::Vector2d g_u = Eigen::Vector2d::Zero();
  Eigen::Vector2d g_z = Eigen::Vector2d::Zero();
};
CloudCentroids ComputeCentroids(std::span<const ParticleRecord> particles);

// The fused centroid g_c. kCentroidShift: g_c = (1 − a)·g_z + a·g_u (eq. 12's solution).
// kCovarianceWeighted: Σ_c⁻¹ = (1−a)Σ_z⁻¹ + aΣ_u⁻¹, g_c = Σ_c((1−a)Σ_z⁻¹g_z + aΣ_u⁻¹g_u), with Σ
// the sample covariances of the (x, y) of each cloud plus covariance_floor_m2 · I.
// Every p_c pose is then p_z + (g_c − g_z), heading unchanged.
Eigen::Vector2d FusedCentroid(FusionMode mode, double a, std::span<const ParticleRecord> particles,
                              const CloudCentroids& centroids, double covariance_floor_m2);

}  // namespace doa::slam
