// The ground-truth degeneracy label of one lidar revolution, from the true geometry: the
// point-to-line information matrix A = Σ n·nᵀ over the surface normals n of the valid returns
// (the translational part of the ICP Hessian, as in localizability analyses). Its eigenvalues
// λmin ≤ λmax say how well the scan constrains the position in the two principal directions; the
// revolution is degenerate when λmin / λmax < the threshold (0 for a pure corridor, whose normals
// are all ±y; 0.2–1 in a furnished room).
#pragma once

#include <cstdint>

#include "sim/world.h"

namespace doa::sim {

struct LabelConfig {
  // Chosen from the shipped scenarios' ratios (sim/README.md, "Degeneracy labels"): the
  // featureless corridors stay below 0.03; the middle of a corridor with door recesses or an end
  // wall 10–25 m away gives 0.04–0.09; junctions, corridor ends and rooms give 0.12–1; the
  // office and the warehouse never go below 0.15.
  double eigen_ratio_threshold = 0.1;
  // Fewer valid returns than this: degenerate whatever the ratio (too little to match).
  int min_returns = 20;
};

struct RevolutionLabel {
  bool degenerate = true;
  double eigen_ratio = 0.0;  // λmin / λmax, in [0, 1]
  int returns = 0;
};

class InformationAccumulator {
 public:
  void Add(Vec2 normal) {
    xx_ += normal.x * normal.x;
    xy_ += normal.x * normal.y;
    yy_ += normal.y * normal.y;
    ++count_;
  }
  void Clear() { *this = InformationAccumulator(); }
  RevolutionLabel Label(const LabelConfig& config) const;

 private:
  double xx_ = 0.0;
  double xy_ = 0.0;
  double yy_ = 0.0;
  int count_ = 0;
};

}  // namespace doa::sim
