#include "slam/scan_information.h"

#include <algorithm>
#include <cmath>

namespace doa::slam {

ScanInformation InformationFromNormalTensor(double sxx, double sxy, double syy,
                                            std::uint32_t normals) {
  ScanInformation info;
  info.matrix << sxx, sxy, sxy, syy;
  info.normals = normals;
  if (normals == 0) return info;
  // Closed-form eigen-decomposition of the symmetric 2×2 matrix.
  const double mean = 0.5 * (sxx + syy);
  const double half_diff = 0.5 * (sxx - syy);
  const double radius = std::sqrt(half_diff * half_diff + sxy * sxy);
  const double lambda_max = mean + radius;
  const double lambda_min = std::max(mean - radius, 0.0);
  info.weak_ratio = lambda_max > 0.0 ? lambda_min / lambda_max : 1.0;
  // The major axis is at ½·atan2(2 sxy, sxx − syy); the weak axis is perpendicular to it.
  const double major = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  info.weak_axis_laser = Eigen::Vector2d(-std::sin(major), std::cos(major));
  return info;
}

}  // namespace doa::slam
