#include "slam/filter_config.h"

#include <fmt/format.h>

#include <cmath>
#include <string>

namespace doa::slam {

namespace {

// Checks lo ≤ value ≤ hi (lo_open/hi_open: strict); the message names the field.
Status CheckRange(const char* field, double value, double lo, double hi, bool lo_open = false) {
  const bool below = lo_open ? !(value > lo) : !(value >= lo);
  if (!std::isfinite(value) || below || value > hi) {
    return Error{
        fmt::format("{} must be in {}{}, {}] (got {})", field, lo_open ? "(" : "[", lo, hi, value)};
  }
  return Status::Ok();
}

}  // namespace

Status ValidateFilterConfig(const FilterConfig& c) {
  const MatcherConfig& m = c.matcher;
  const struct {
    const char* field;
    double value, lo, hi;
    bool lo_open;
  } checks[] = {
      {"particles", static_cast<double>(c.particles), 1, 4096, false},
      {"delta_m", c.delta_m, 0.005, 1.0, false},
      {"max_range_m", c.max_range_m, -1.0, 1000.0, false},
      {"max_urange_m", c.max_urange_m, -1.0, 1000.0, false},
      {"beams.one_per_cell_m", c.beams.one_per_cell_m, 0.0, 1.0, false},
      {"beams.match_beams", static_cast<double>(c.beams.match_beams), 0, 2048, false},
      {"beams.coarse_stride", static_cast<double>(c.beams.coarse_stride), 1, 64, false},
      {"beams.coarse_refinements", static_cast<double>(c.beams.coarse_refinements), 0, 30, false},
      {"linear_update_m", c.linear_update_m, 0.0, 100.0, false},
      {"angular_update_rad", c.angular_update_rad, 0.0, 10.0, false},
      {"temporal_update_s", c.temporal_update_s, -1.0, 3600.0, false},
      {"resample_threshold", c.resample_threshold, 0.0, 1.0, false},
      {"ogain", c.ogain, 0.0, 1e6, true},
      {"motion.srr", c.motion.srr, 0.0, 10.0, false},
      {"motion.srt", c.motion.srt, 0.0, 10.0, false},
      {"motion.str", c.motion.str, 0.0, 10.0, false},
      {"motion.stt", c.motion.stt, 0.0, 10.0, false},
      {"matcher.sigma", m.sigma, 0.0, 10.0, true},
      {"matcher.kernel_size", static_cast<double>(m.kernel_size), 0, 5, false},
      {"matcher.lstep_m", m.lstep_m, 0.0, 10.0, true},
      {"matcher.astep_rad", m.astep_rad, 0.0, 3.2, true},
      {"matcher.iterations", static_cast<double>(m.iterations), 0, 30, false},
      {"matcher.lsigma", m.lsigma, 0.0, 10.0, true},
      {"matcher.lskip", static_cast<double>(m.lskip), 0, 63, false},
      {"matcher.minimum_score", m.minimum_score, -1e9, 1e9, false},
      {"matcher.free_cell_ratio", m.free_cell_ratio, 0.0, 10.0, false},
      {"matcher.hessian_step_m", m.hessian_step_m, 0.0, 1.0, true},
      {"matcher.hessian_step_rad", m.hessian_step_rad, 0.0, 1.0, true},
      {"fusion_covariance_floor_m2", c.fusion_covariance_floor_m2, 0.0, 100.0, true},
      {"fusion_score_tolerance", c.fusion_score_tolerance, 0.0, 1.0, false},
      {"fusion_factor_deadband", c.fusion_factor_deadband, 0.0, 0.95, false},
      {"worker_threads", static_cast<double>(c.worker_threads), 0, 64, false},
  };
  for (const auto& check : checks) {
    Status s = CheckRange(check.field, check.value, check.lo, check.hi, check.lo_open);
    if (!s.ok()) return s;
  }
  if (c.max_range_m > 0.0 && c.max_urange_m > c.max_range_m) {
    return Error{fmt::format("max_urange_m ({}) must not exceed max_range_m ({})", c.max_urange_m,
                             c.max_range_m)};
  }
  for (const auto& [field, value] : {std::pair{"laser_mount.x_m", c.laser_mount.x_m},
                                     std::pair{"laser_mount.y_m", c.laser_mount.y_m},
                                     std::pair{"laser_mount.yaw_rad", c.laser_mount.yaw_rad}}) {
    if (!std::isfinite(value))
      return Error{fmt::format("{} must be finite (got {})", field, value)};
  }
  return Status::Ok();
}

}  // namespace doa::slam
