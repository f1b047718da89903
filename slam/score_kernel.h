// The inner step of GMapping's score for its kernelSize 1: the squared distance from a beam
// endpoint to the nearest mean hit point among the occupied cells of its 3×3 neighbourhood.
// Internal to the scan matcher; a header so that the test can hold the NEON kernel against the
// plain one.
//
// Units are cells: the endpoint is (rx, ry) from the centre of its cell, |rx|, |ry| ≤ 0.5, and
// cell (dx, dy) of the window has its mean at (dx + mean_dx/65536, dy + mean_dy/65536). The
// arithmetic is float, in one order that both kernels follow operation for operation (no fused
// multiply-add: the build has -ffp-contract=off), so they return the same bits on x86-64 and
// aarch64. A row is read as four consecutive cells starting at dx = −1; the fourth lane is
// masked (its x distance is +∞), which is why Tile has a guard cell after its last row.
#pragma once

#include <cstddef>
#include <limits>

#include "slam/occupancy_grid.h"

#if defined(__ARM_NEON)
#include <arm_neon.h>
#endif

namespace doa::slam::internal {

inline constexpr float kNoMatchD2 = std::numeric_limits<float>::infinity();

// rows[0..2] point at the cells (−1, dy) for dy = −1, 0, 1; each row has four readable cells.
// Returns kNoMatchD2 when no cell of the window is occupied.
inline float NearestMeanD2Reference(const Cell* const rows[3], float rx, float ry) {
  constexpr float kUnit = 1.0F / 65536.0F;
  float best = kNoMatchD2;
  for (int r = 0; r < 3; ++r) {
    const float ay = ry - static_cast<float>(r - 1);
    for (int c = 0; c < 3; ++c) {
      const Cell& cell = rows[r][c];
      const float ax = rx - static_cast<float>(c - 1);
      const float mx = ax - static_cast<float>(cell.mean_dx) * kUnit;
      const float my = ay - static_cast<float>(cell.mean_dy) * kUnit;
      const float d2 = mx * mx + my * my;
      // Same test as Cell::IsOccupied (hits/visits > 0.1), written branch-free.
      const bool occupied = 10U * cell.hits > cell.visits;
      best = occupied && d2 < best ? d2 : best;
    }
  }
  return best;
}

#if defined(__ARM_NEON)
// One row: vld4 splits four cells into mean_dx, mean_dy, hits and visits lanes.
inline float32x4_t NearestMeanD2Row(const Cell* row, float32x4_t ax, float ay, float32x4_t best) {
  static_assert(sizeof(Cell) == 8 && alignof(Cell) == 2, "vld4 of four int16 fields");
  const int16x4x4_t cells = vld4_s16(reinterpret_cast<const std::int16_t*>(row));
  // Exact: int16 / 65536 fits a float's mantissa (vcvt with 16 fraction bits).
  const float32x4_t mean_x = vcvtq_n_f32_s32(vmovl_s16(cells.val[0]), 16);
  const float32x4_t mean_y = vcvtq_n_f32_s32(vmovl_s16(cells.val[1]), 16);
  const float32x4_t mx = vsubq_f32(ax, mean_x);
  const float32x4_t my = vsubq_f32(vdupq_n_f32(ay), mean_y);
  const float32x4_t d2 = vaddq_f32(vmulq_f32(mx, mx), vmulq_f32(my, my));
  const uint32x4_t hits10 = vmulq_n_u32(vmovl_u16(vreinterpret_u16_s16(cells.val[2])), 10U);
  const uint32x4_t occupied = vcgtq_u32(hits10, vmovl_u16(vreinterpret_u16_s16(cells.val[3])));
  return vminq_f32(best, vbslq_f32(occupied, d2, vdupq_n_f32(kNoMatchD2)));
}

inline float NearestMeanD2(const Cell* const rows[3], float rx, float ry) {
  // ax per lane = rx − dx for dx = −1, 0, 1, and +∞ for the fourth (masked) cell.
  const float32x4_t dx = {-1.0F, 0.0F, 1.0F, -kNoMatchD2};
  const float32x4_t ax = vsubq_f32(vdupq_n_f32(rx), dx);
  float32x4_t best = vdupq_n_f32(kNoMatchD2);
  best = NearestMeanD2Row(rows[0], ax, ry + 1.0F, best);
  best = NearestMeanD2Row(rows[1], ax, ry, best);
  best = NearestMeanD2Row(rows[2], ax, ry - 1.0F, best);
  return vminvq_f32(best);
}
#else
inline float NearestMeanD2(const Cell* const rows[3], float rx, float ry) {
  return NearestMeanD2Reference(rows, rx, ry);
}
#endif

}  // namespace doa::slam::internal
