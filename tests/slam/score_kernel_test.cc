#include "slam/score_kernel.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>

namespace doa::slam::internal {
namespace {

// Three rows of four cells (the fourth is the masked lane the kernel reads past the window).
struct Window {
  Cell cells[3][4] = {};
  const Cell* rows[3] = {cells[0], cells[1], cells[2]};
};

Cell Occupied(std::int16_t mean_dx, std::int16_t mean_dy) { return {mean_dx, mean_dy, 5, 10}; }

TEST(ScoreKernel, NearestOccupiedMeanInCellUnits) {
  Window w;
  // Cell (+1, 0) occupied with its mean at its centre; the endpoint at (0.5, 0) of the centre
  // cell is half a cell from it.
  w.cells[1][2] = Occupied(0, 0);
  EXPECT_FLOAT_EQ(NearestMeanD2(w.rows, 0.5F, 0.0F), 0.25F);
  // A closer occupied cell wins: (0, −1) with its mean a quarter cell above its centre.
  w.cells[0][1] = Occupied(0, 16384);
  EXPECT_FLOAT_EQ(NearestMeanD2(w.rows, 0.0F, -0.5F), 0.25F * 0.25F);
}

TEST(ScoreKernel, FreeUnknownAndMaskedCellsNeverMatch) {
  Window w;
  EXPECT_EQ(NearestMeanD2(w.rows, 0.1F, 0.2F), kNoMatchD2);  // all unknown
  w.cells[1][1] = {0, 0, 1, 10};                             // occupancy 0.1: not occupied
  EXPECT_EQ(NearestMeanD2(w.rows, 0.1F, 0.2F), kNoMatchD2);
  for (auto& row : w.cells) row[3] = Occupied(0, 0);  // the masked fourth lane
  EXPECT_EQ(NearestMeanD2(w.rows, 0.5F, 0.0F), kNoMatchD2);
}

// The NEON kernels (aarch64) must return the reference's bits, so the filter's trajectory is the
// same on the board as on the host; natively both names are the same functions.
TEST(ScoreKernel, VectorKernelEqualsReferenceBitForBit) {
  std::mt19937 prng(7);
  std::uniform_int_distribution<int> mean(-32768, 32767);
  std::uniform_int_distribution<int> visits(0, 40);
  std::uniform_real_distribution<float> offset(-0.5F, 0.5F);
  int matched = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Window w;
    for (auto& row : w.cells) {
      for (Cell& c : row) {
        const int v = visits(prng);
        c = {static_cast<std::int16_t>(mean(prng)), static_cast<std::int16_t>(mean(prng)),
             static_cast<std::uint16_t>(v == 0 ? 0 : prng() % static_cast<unsigned>(v + 1)),
             static_cast<std::uint16_t>(v)};
      }
    }
    const float rx = offset(prng);
    const float ry = offset(prng);
    DecodedWindow vector_window;
    DecodedWindow reference_window;
    DecodeWindow(w.rows, vector_window);
    DecodeWindowReference(w.rows, reference_window);
    for (int i = 0; i < 12; ++i) {
      ASSERT_EQ(std::bit_cast<std::uint32_t>(vector_window.x[i]),
                std::bit_cast<std::uint32_t>(reference_window.x[i]))
          << "trial " << trial << " lane " << i;
      ASSERT_EQ(std::bit_cast<std::uint32_t>(vector_window.y[i]),
                std::bit_cast<std::uint32_t>(reference_window.y[i]))
          << "trial " << trial << " lane " << i;
    }
    const float vector = NearestD2(vector_window, rx, ry);
    const float reference = NearestD2Reference(reference_window, rx, ry);
    ASSERT_EQ(std::bit_cast<std::uint32_t>(vector), std::bit_cast<std::uint32_t>(reference))
        << "trial " << trial;
    if (reference < kNoMatchD2) ++matched;
  }
  EXPECT_GT(matched, 15000);  // the random windows mostly contain an occupied cell
}

}  // namespace
}  // namespace doa::slam::internal
