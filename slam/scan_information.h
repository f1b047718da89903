// How well one scan constrains the robot's position, direction by direction: the scan seen as
// point-to-line constraints, I = Σ n·nᵀ over the surface normals n at the beam endpoints (laser
// frame). Its weak eigenvector is the direction the scan constrains least — the axis of a
// corridor, where every normal points across it — and λ_min/λ_max says how weak that is (0 for
// two parallel walls, 1 for a round room). The DOA fusion compensates along that direction only
// (slam/fusion.h, FusionMode::kDegenerateDirection). Computed once per update from the scan
// alone (no map, no particle), in O(beams), by the beam selection (slam/beam_selection.h).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "common/laser_scan.h"

namespace doa::slam {

struct ScanInformation {
  Eigen::Matrix2d matrix = Eigen::Matrix2d::Zero();            // Σ n·nᵀ, laser frame
  Eigen::Vector2d weak_axis_laser = Eigen::Vector2d::UnitX();  // unit eigenvector of λ_min
  double weak_ratio = 1.0;    // λ_min / λ_max ∈ [0, 1]; 1 when there are no normals
  std::uint32_t normals = 0;  // beams with an estimated normal
};

// The eigen-decomposition of Σ n·nᵀ = [sxx sxy; sxy syy] over `normals` unit normals.
ScanInformation InformationFromNormalTensor(double sxx, double sxy, double syy,
                                            std::uint32_t normals);

}  // namespace doa::slam
