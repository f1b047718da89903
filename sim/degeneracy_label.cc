#include "sim/degeneracy_label.h"

#include <algorithm>
#include <cmath>

namespace doa::sim {

RevolutionLabel InformationAccumulator::Label(const LabelConfig& config) const {
  RevolutionLabel label;
  label.returns = count_;
  // Eigenvalues of the symmetric 2×2 [[xx, xy], [xy, yy]] in closed form.
  const double mean = 0.5 * (xx_ + yy_);
  const double radius = std::hypot(0.5 * (xx_ - yy_), xy_);
  const double lambda_max = mean + radius;
  const double lambda_min = std::max(0.0, mean - radius);
  label.eigen_ratio = lambda_max > 0.0 ? lambda_min / lambda_max : 0.0;
  label.degenerate =
      count_ < config.min_returns || label.eigen_ratio < config.eigen_ratio_threshold;
  return label;
}

}  // namespace doa::sim
