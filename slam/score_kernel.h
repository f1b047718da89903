// The inner step of GMapping's score for its kernelSize 1: the squared distance from a beam
// endpoint to the nearest mean hit point among the occupied cells of its 3×3 neighbourhood.
// Internal to the scan matcher; a header so that the test can hold the NEON kernels against the
// plain ones.
//
// Two steps, so that a hill climb can keep the first (slam/scan_matcher.h, WindowCache): a
// window's cells are decoded once into their mean hit points relative to the window's centre
// cell, in cell units — X = dx + mean_dx/65536, Y = dy + mean_dy/65536, both exact in float, +∞
// for a cell that is not occupied — and the distance from the endpoint (rx, ry), |rx|, |ry| ≤ ½
// from the centre of its cell, is then min over the cells of (rx − X)² + (ry − Y)². The
// arithmetic is float, in one order that both kernels follow operation for operation (no fused
// multiply-add: the build has -ffp-contract=off), so they return the same bits on x86-64 and
// aarch64. A row is decoded from four consecutive cells starting at dx = −1; the fourth lane is
// +∞ whatever the cell holds, which is why Tile has a guard cell after its last row.
#pragma once

#include <cstddef>
#include <limits>

#include "slam/occupancy_grid.h"

#if defined(__ARM_NEON)
#include <arm_neon.h>
#endif

namespace doa::slam::internal {

inline constexpr float kNoMatchD2 = std::numeric_limits<float>::infinity();

// Three rows of four lanes (dx = −1, 0, 1 and the masked fourth).
struct DecodedWindow {
  alignas(16) float x[12];
  alignas(16) float y[12];
};

// rows[0..2] point at the cells (−1, dy) for dy = −1, 0, 1; each row has four readable cells.
inline void DecodeWindowReference(const Cell* const rows[3], DecodedWindow& out) {
  constexpr float kUnit = 1.0F / 65536.0F;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      const Cell& cell = rows[r][c];
      // Same test as Cell::IsOccupied (hits/visits > 0.1).
      const bool occupied = c < 3 && 10U * cell.hits > cell.visits;
      const int i = 4 * r + c;
      out.x[i] = occupied ? static_cast<float>(c - 1) + static_cast<float>(cell.mean_dx) * kUnit
                          : kNoMatchD2;
      out.y[i] = occupied ? static_cast<float>(r - 1) + static_cast<float>(cell.mean_dy) * kUnit
                          : kNoMatchD2;
    }
  }
}

// kNoMatchD2 when no cell of the window is occupied.
inline float NearestD2Reference(const DecodedWindow& w, float rx, float ry) {
  float best = kNoMatchD2;
  for (int i = 0; i < 12; ++i) {
    const float mx = rx - w.x[i];
    const float my = ry - w.y[i];
    const float d2 = mx * mx + my * my;
    best = d2 < best ? d2 : best;
  }
  return best;
}

#if defined(__ARM_NEON)
inline void DecodeWindow(const Cell* const rows[3], DecodedWindow& out) {
  static_assert(sizeof(Cell) == 8 && alignof(Cell) == 2, "vld4 of four int16 fields");
  const float32x4_t dx = {-1.0F, 0.0F, 1.0F, 0.0F};
  const uint32x4_t real_lane = {~0U, ~0U, ~0U, 0U};
  const float32x4_t never = vdupq_n_f32(kNoMatchD2);
  for (int r = 0; r < 3; ++r) {
    // vld4 splits four cells into mean_dx, mean_dy, hits and visits lanes.
    const int16x4x4_t cells = vld4_s16(reinterpret_cast<const std::int16_t*>(rows[r]));
    // Exact: int16 / 65536 fits a float's mantissa (vcvt with 16 fraction bits), and so does
    // the sum with dx ∈ {−1, 0, 1}: the same value as the reference's mean·2⁻¹⁶ + dx.
    const float32x4_t x = vaddq_f32(dx, vcvtq_n_f32_s32(vmovl_s16(cells.val[0]), 16));
    const float32x4_t y = vaddq_f32(vdupq_n_f32(static_cast<float>(r - 1)),
                                    vcvtq_n_f32_s32(vmovl_s16(cells.val[1]), 16));
    const uint32x4_t hits10 = vmulq_n_u32(vmovl_u16(vreinterpret_u16_s16(cells.val[2])), 10U);
    const uint32x4_t occupied =
        vandq_u32(vcgtq_u32(hits10, vmovl_u16(vreinterpret_u16_s16(cells.val[3]))), real_lane);
    vst1q_f32(out.x + 4 * r, vbslq_f32(occupied, x, never));
    vst1q_f32(out.y + 4 * r, vbslq_f32(occupied, y, never));
  }
}

inline float NearestD2(const DecodedWindow& w, float rx, float ry) {
  const float32x4_t ax = vdupq_n_f32(rx);
  const float32x4_t ay = vdupq_n_f32(ry);
  float32x4_t best = vdupq_n_f32(kNoMatchD2);
  for (int r = 0; r < 3; ++r) {
    const float32x4_t mx = vsubq_f32(ax, vld1q_f32(w.x + 4 * r));
    const float32x4_t my = vsubq_f32(ay, vld1q_f32(w.y + 4 * r));
    best = vminq_f32(best, vaddq_f32(vmulq_f32(mx, mx), vmulq_f32(my, my)));
  }
  return vminvq_f32(best);
}
#else
inline void DecodeWindow(const Cell* const rows[3], DecodedWindow& out) {
  DecodeWindowReference(rows, out);
}
inline float NearestD2(const DecodedWindow& w, float rx, float ry) {
  return NearestD2Reference(w, rx, ry);
}
#endif

// The window's distance in one call (no window kept).
inline float NearestMeanD2(const Cell* const rows[3], float rx, float ry) {
  DecodedWindow w;
  DecodeWindow(rows, w);
  return NearestD2(w, rx, ry);
}

}  // namespace doa::slam::internal
