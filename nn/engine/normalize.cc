#include "nn/engine/normalize.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace doa::nn {

std::string_view NormalizationName(std::uint32_t id) {
  if (id == kFixedScaleNormalization) return "fixed-scale";
  if (id == kCloudScaleNormalization) return "cloud-scale";
  if (id == kMinorAxisScaleNormalization) return "minor-axis-scale";
  return "unknown";
}

Result<std::uint32_t> ParseNormalizationName(std::string_view name) {
  if (name == "fixed-scale") return kFixedScaleNormalization;
  if (name == "cloud-scale") return kCloudScaleNormalization;
  if (name == "minor-axis-scale") return kMinorAxisScaleNormalization;
  return Error{"normalisation '" + std::string(name) +
               "' is not fixed-scale, cloud-scale or minor-axis-scale"};
}

Status ValidateNormalization(const InputNormalization& normalization) {
  if (normalization.id != kFixedScaleNormalization &&
      normalization.id != kCloudScaleNormalization &&
      normalization.id != kMinorAxisScaleNormalization) {
    return Error{"normalization_id " + std::to_string(normalization.id) +
                 " is not a normalisation BuildToken implements (1 fixed-scale, 2 cloud-scale, "
                 "3 minor-axis-scale)"};
  }
  if (!std::isfinite(normalization.scale_per_m) || !(normalization.scale_per_m > 0.0F)) {
    return Error{"input_scale_per_m " + std::to_string(normalization.scale_per_m) +
                 " is not a positive number"};
  }
  return Status::Ok();
}

TokenInput BuildToken(std::span<const Pose2D, kParticles> motion_poses,
                      std::span<const Pose2D, kParticles> matched_poses,
                      const InputNormalization& normalization) {
  double sum_x = 0.0;
  double sum_y = 0.0;
  double sum_sin = 0.0;
  double sum_cos = 0.0;
  for (const Pose2D& p : motion_poses) {
    sum_x += p.x_m;
    sum_y += p.y_m;
    sum_sin += std::sin(p.yaw_rad);
    sum_cos += std::cos(p.yaw_rad);
  }
  const double gx = sum_x / kParticles;
  const double gy = sum_y / kParticles;
  // atan2(0, 0) = 0: a cloud with no mean direction keeps the world axes.
  const double heading = std::atan2(sum_sin, sum_cos);
  const double c = std::cos(heading);
  const double s = std::sin(heading);
  double scale = static_cast<double>(normalization.scale_per_m);
  double limit = HUGE_VAL;
  if (normalization.id == kCloudScaleNormalization) {
    double sum_sq_m2 = 0.0;
    for (const Pose2D& p : motion_poses) {
      sum_sq_m2 += (p.x_m - gx) * (p.x_m - gx) + (p.y_m - gy) * (p.y_m - gy);
    }
    const double rms_spread_m = std::sqrt(sum_sq_m2 / kParticles);
    // scale = min(largest, 1/s_u), written so that s_u = 0 needs no division.
    if (rms_spread_m * scale > 1.0) scale = 1.0 / rms_spread_m;
    limit = static_cast<double>(kMaxCloudScaledValue);
  } else if (normalization.id == kMinorAxisScaleNormalization) {
    double xx = 0.0;
    double yy = 0.0;
    double xy = 0.0;
    for (const Pose2D& p : motion_poses) {
      xx += (p.x_m - gx) * (p.x_m - gx);
      yy += (p.y_m - gy) * (p.y_m - gy);
      xy += (p.x_m - gx) * (p.y_m - gy);
    }
    xx /= kParticles;
    yy /= kParticles;
    xy /= kParticles;
    // Smaller eigenvalue of [[xx, xy], [xy, yy]]; rounding can leave it a hair below 0.
    const double half_trace = 0.5 * (xx + yy);
    const double half_gap = 0.5 * (xx - yy);
    const double minor_variance_m2 =
        std::max(0.0, half_trace - std::sqrt(half_gap * half_gap + xy * xy));
    const double minor_spread_m = std::sqrt(minor_variance_m2);
    if (minor_spread_m * scale > 1.0) scale = 1.0 / minor_spread_m;
    limit = static_cast<double>(kMaxCloudScaledValue);
  }

  TokenInput token;
  auto put = [&](int point, const Pose2D& p) {
    const double dx = p.x_m - gx;
    const double dy = p.y_m - gy;
    const auto index = static_cast<std::size_t>(2 * point);
    token.values[index] = static_cast<float>(std::clamp((c * dx + s * dy) * scale, -limit, limit));
    token.values[index + 1] =
        static_cast<float>(std::clamp((c * dy - s * dx) * scale, -limit, limit));
  };
  for (int i = 0; i < kParticles; ++i) {
    const auto particle = static_cast<std::size_t>(i);
    put(2 * i, matched_poses[particle]);
    put(2 * i + 1, motion_poses[particle]);
  }
  return token;
}

TokenInput BuildToken(std::span<const Pose2D, kParticles> motion_poses,
                      std::span<const Pose2D, kParticles> matched_poses, float input_scale_per_m) {
  return BuildToken(motion_poses, matched_poses,
                    InputNormalization{kFixedScaleNormalization, input_scale_per_m});
}

}  // namespace doa::nn
