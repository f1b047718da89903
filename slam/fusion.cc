#include "slam/fusion.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace doa::slam {

CloudCentroids ComputeCentroids(std::span<const ParticleRecord> particles) {
  CloudCentroids c;
  if (particles.empty()) return c;
  for (const ParticleRecord& p : particles) {
    c.g_u += Eigen::Vector2d(p.motion_pose.x_m, p.motion_pose.y_m);
    c.g_z += Eigen::Vector2d(p.matched_pose.x_m, p.matched_pose.y_m);
  }
  const double n = static_cast<double>(particles.size());
  c.g_u /= n;
  c.g_z /= n;
  return c;
}

std::string_view FusionModeName(FusionMode mode) {
  switch (mode) {
    case FusionMode::kCentroidShift:
      return "centroid";
    case FusionMode::kCovarianceWeighted:
      return "covariance";
    case FusionMode::kDegenerateDirection:
      return "directional";
  }
  return "centroid";
}

std::optional<FusionMode> ParseFusionMode(std::string_view name) {
  for (FusionMode m : {FusionMode::kCentroidShift, FusionMode::kCovarianceWeighted,
                       FusionMode::kDegenerateDirection}) {
    if (name == FusionModeName(m)) return m;
  }
  return std::nullopt;
}

double WeakAxisWeight(double a, double weak_ratio) {
  if (!(a > 0.0)) return 0.0;
  if (!(a < 1.0)) return 1.0;
  const double r = std::clamp(weak_ratio, 0.0, 1.0);
  return a / (a + (1.0 - a) * r);
}

Pose2D DirectionalFusedPose(double a, const ParticleRecord& particle,
                            const ScanInformation& scan_information, double laser_yaw_offset_rad) {
  const Eigen::Vector2d& weak_axis_laser = scan_information.weak_axis_laser;
  const double w = WeakAxisWeight(a, scan_information.weak_ratio);
  const Pose2D& z = particle.matched_pose;
  const Pose2D& u = particle.motion_pose;
  const double yaw = z.yaw_rad + laser_yaw_offset_rad;
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  const double ex = c * weak_axis_laser.x() - s * weak_axis_laser.y();
  const double ey = s * weak_axis_laser.x() + c * weak_axis_laser.y();
  const double along = w * (ex * (u.x_m - z.x_m) + ey * (u.y_m - z.y_m));
  return {z.x_m + along * ex, z.y_m + along * ey, z.yaw_rad};
}

namespace {

template <class PoseOf>
Eigen::Matrix2d SampleCovariance(std::span<const ParticleRecord> particles,
                                 const Eigen::Vector2d& mean, double floor_m2, PoseOf pose_of) {
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const ParticleRecord& p : particles) {
    const Pose2D& pose = pose_of(p);
    const Eigen::Vector2d d(pose.x_m - mean.x(), pose.y_m - mean.y());
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(particles.size());
  cov += floor_m2 * Eigen::Matrix2d::Identity();
  return cov;
}

}  // namespace

Eigen::Vector2d FusedCentroid(FusionMode mode, double a, std::span<const ParticleRecord> particles,
                              const CloudCentroids& centroids, double covariance_floor_m2) {
  if (mode == FusionMode::kCentroidShift || particles.empty()) {
    return (1.0 - a) * centroids.g_z + a * centroids.g_u;
  }
  const Eigen::Matrix2d info_u =
      SampleCovariance(particles, centroids.g_u, covariance_floor_m2,
                       [](const ParticleRecord& p) -> const Pose2D& { return p.motion_pose; })
          .inverse();
  const Eigen::Matrix2d info_z =
      SampleCovariance(particles, centroids.g_z, covariance_floor_m2,
                       [](const ParticleRecord& p) -> const Pose2D& { return p.matched_pose; })
          .inverse();
  const Eigen::Matrix2d info_c = (1.0 - a) * info_z + a * info_u;
  return info_c.inverse() * ((1.0 - a) * info_z * centroids.g_z + a * info_u * centroids.g_u);
}

}  // namespace doa::slam
