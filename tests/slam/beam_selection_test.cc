// The beam selection (slam/beam_selection.h), the scan's information (slam/scan_information.h)
// and the thinned registration (slam/scan_registration.h) on synthetic scans.
#include "slam/beam_selection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <set>
#include <utility>

#include "slam/occupancy_grid.h"
#include "slam/scan_registration.h"
#include "tests/support/synthetic_world.h"

namespace doa::slam {
namespace {

using testing::CorridorWorld;
using testing::MakeScan;
using testing::RoomWorld;

constexpr int kM10pBeams = 1667;

struct Selection {
  std::unique_ptr<BeamSelectionScratch> scratch = std::make_unique<BeamSelectionScratch>();
  std::unique_ptr<SelectedBeams> out = std::make_unique<SelectedBeams>();
};

Selection Select(const LaserScan& scan, const FilterConfig& config) {
  Selection s;
  SelectBeams(scan, ResolveRangeLimits(config, scan), config, *s.scratch, *s.out);
  return s;
}

TEST(BeamSelection, GMappingDefaultsKeepEveryUsableBeamInOrder) {
  const LaserScan scan = MakeScan(RoomWorld(), {0.3, -0.2, 0.4}, 360);
  const FilterConfig config;
  const Selection s = Select(scan, config);
  BeamSet every;
  PrepareMatchBeams(scan, ResolveRangeLimits(config, scan), config.delta_m,
                    config.matcher.free_cell_ratio, 1, every);
  ASSERT_EQ(s.out->match.count, every.count);
  for (std::uint32_t i = 0; i < every.count; ++i) {
    EXPECT_EQ(s.out->match.hit_x[i], every.hit_x[i]);
    EXPECT_EQ(s.out->match.hit_y[i], every.hit_y[i]);
    EXPECT_EQ(s.out->match.free_x[i], every.free_x[i]);
  }
  EXPECT_EQ(s.out->coarse.count, every.count);  // coarse_stride 1
}

TEST(BeamSelection, KeepsOneBeamPerEndpointCell) {
  const LaserScan scan = MakeScan(RoomWorld(), {0.0, 0.0, 0.0}, kM10pBeams);
  FilterConfig config;
  config.beams.one_per_cell_m = 0.05;
  const Selection s = Select(scan, config);
  EXPECT_LT(s.out->match.count, s.out->usable / 2) << "a room 1-5 m away: most beams share cells";
  // The cell of an endpoint as the selection computes it (from the float endpoint).
  auto cell = [](double v) {
    return std::lround(std::floor(static_cast<double>(static_cast<float>(v)) * (1.0 / 0.05)));
  };
  std::set<std::pair<long, long>> cells;
  for (std::uint32_t i = 0; i < s.out->match.count; ++i) {
    const bool inserted =
        cells.emplace(cell(s.out->match.hit_x[i]), cell(s.out->match.hit_y[i])).second;
    EXPECT_TRUE(inserted) << "two matched beams end in one cell (beam " << i << ")";
  }
}

// A corridor with one door frame: the walls' beams have normals across the corridor, the frame's
// along it. Capped to a few beams, normal-space sampling keeps the frame's beams.
TEST(BeamSelection, NormalSpaceSamplingKeepsTheFewBeamsAlongTheAxis) {
  auto world = CorridorWorld();
  world.push_back({3.0, 1.0, 3.0, 0.6});  // a 40 cm jamb facing along x
  const LaserScan scan = MakeScan(world, {0.0, 0.0, 0.0}, kM10pBeams);
  FilterConfig config;
  config.beams.one_per_cell_m = 0.05;
  config.beams.match_beams = 64;
  const Selection s = Select(scan, config);
  ASSERT_EQ(s.out->match.count, 64U);
  int jamb = 0;
  for (std::uint32_t i = 0; i < s.out->match.count; ++i) {
    if (std::abs(s.out->match.hit_x[i] - 3.0) < 0.02 && s.out->match.hit_y[i] > 0.62 &&
        s.out->match.hit_y[i] < 0.98) {
      ++jamb;
    }
  }
  // 8 jamb cells of 5 cm; a stride of 1667/64 would keep about one of its beams.
  EXPECT_GE(jamb, 6) << "jamb beams among the 64 kept";
}

TEST(ScanInformation, ACorridorIsWeakAlongItsAxisAndARoomIsNot) {
  const LaserScan corridor = MakeScan(CorridorWorld(), {0.0, 0.0, 0.3}, kM10pBeams);
  FilterConfig config;
  config.beams.one_per_cell_m = 0.05;
  const ScanInformation c = Select(corridor, config).out->information;
  EXPECT_LT(c.weak_ratio, 0.01);
  // The laser looks 0.3 rad to the left of the corridor's axis: the weak axis is at −0.3 rad.
  EXPECT_NEAR(
      std::abs(c.weak_axis_laser.x() * std::cos(-0.3) + c.weak_axis_laser.y() * std::sin(-0.3)),
      1.0, 1e-3);
  const ScanInformation r =
      Select(MakeScan(RoomWorld(), {0.0, 0.0, 0.0}, kM10pBeams), config).out->information;
  EXPECT_GT(r.weak_ratio, 0.3);
  EXPECT_GT(r.normals, 100U);
}

// Thinned rays: every cell the full registration visits is still visited (within the rays'
// half-cell spacing at the edges), every hit is the same, the weighted visits add up to the
// full registration's, and the cells read occupied or free alike.
TEST(ThinnedRegistration, VisitsTheSameCellsWithTheSameWeightAndKeepsEveryHit) {
  const Pose2D pose{0.2, -0.3, 0.1};
  const LaserScan scan = MakeScan(RoomWorld(), pose, kM10pBeams);
  const FilterConfig config;
  const RangeLimits limits = ResolveRangeLimits(config, scan);
  TilePool pool;
  OccupancyGrid full(pool, 0.05);
  OccupancyGrid thin(pool, 0.05);
  auto beams = std::make_unique<RegistrationBeams>();
  PrepareRegistrationBeams(scan, limits, false, false, 0.05, *beams);
  RegisterScan(full, *beams, pose);
  PrepareRegistrationBeams(scan, limits, false, true, 0.05, *beams);
  RegisterScan(thin, *beams, pose);
  int min_ix = 0, min_iy = 0, max_ix = 0, max_iy = 0;
  ASSERT_TRUE(full.KnownBounds(min_ix, min_iy, max_ix, max_iy));
  long full_visits = 0, thin_visits = 0, known_full = 0, known_both = 0, occupied_differs = 0;
  for (int iy = min_iy; iy <= max_iy; ++iy) {
    for (int ix = min_ix; ix <= max_ix; ++ix) {
      const Cell& a = full.At(ix, iy);
      const Cell& b = thin.At(ix, iy);
      full_visits += a.visits;
      thin_visits += b.visits;
      EXPECT_EQ(a.hits, b.hits) << "cell " << ix << ", " << iy;
      if (a.hits > 0) {
        EXPECT_EQ(a.mean_dx, b.mean_dx);
      }
      if (a.visits > 0) {
        ++known_full;
        if (b.visits > 0) ++known_both;
        if (a.IsOccupied() != b.IsOccupied()) ++occupied_differs;
      }
    }
  }
  EXPECT_GT(static_cast<double>(known_both), 0.995 * static_cast<double>(known_full))
      << known_both << " of " << known_full;
  // A thinned ray's 4-connected traversal visits |Δx| + |Δy| cells where the full
  // registration's Bresenham line visits max(|Δx|, |Δy|): ≈ 1.27 / 0.90 = 1.41× over all
  // directions, with the weights making up for the untraced rays.
  const double ratio = static_cast<double>(thin_visits) / static_cast<double>(full_visits);
  EXPECT_GT(ratio, 1.2) << "thin " << thin_visits << " full " << full_visits;
  EXPECT_LT(ratio, 1.6) << "thin " << thin_visits << " full " << full_visits;
  EXPECT_LT(static_cast<double>(occupied_differs), 0.01 * static_cast<double>(known_full))
      << occupied_differs << " of " << known_full;
}

}  // namespace
}  // namespace doa::slam
