#include "slam/occupancy_grid.h"

#include <gtest/gtest.h>

#include "slam/scan_registration.h"

namespace doa::slam {
namespace {

TileWindow WindowFor(const OccupancyGrid& g, int lo, int hi) {
  return OccupancyGrid::WindowCovering(g.window(), lo, lo, hi, hi);
}

TEST(OccupancyGrid, CellIndexRoundsToNearestCentre) {
  TilePool pool;
  const OccupancyGrid g(pool, 0.05);
  EXPECT_EQ(g.CellIndex(0.0), 0);
  EXPECT_EQ(g.CellIndex(0.024), 0);
  EXPECT_EQ(g.CellIndex(0.026), 1);
  EXPECT_EQ(g.CellIndex(-0.024), 0);
  EXPECT_EQ(g.CellIndex(-0.026), -1);
  EXPECT_EQ(g.CellIndex(-10.0), -200);
}

TEST(OccupancyGrid, HitsVisitsAndMeanHitPoint) {
  TilePool pool;
  OccupancyGrid g(pool, 0.05);
  g.EnsureWindow(WindowFor(g, -50, 50));
  EXPECT_EQ(g.At(3, -4).visits, 0);
  g.AddHit(3, -4, 0.16, -0.21);
  g.AddHit(3, -4, 0.14, -0.19);
  g.AddVisit(3, -4);
  const Cell& c = g.At(3, -4);
  EXPECT_EQ(c.hits, 2);
  EXPECT_EQ(c.visits, 3);
  EXPECT_TRUE(c.IsOccupied());
  EXPECT_NEAR(g.MeanX(3, c), 0.15, 1e-5);
  EXPECT_NEAR(g.MeanY(-4, c), -0.20, 1e-5);
  // Outside the window: unknown, never a crash.
  EXPECT_EQ(g.At(100000, 100000).visits, 0);
  EXPECT_TRUE(g.At(100000, 100000).IsFreeOrUnknown());
}

TEST(OccupancyGrid, OccupancyThresholdMatchesGmapping) {
  Cell c;
  c.hits = 1;
  c.visits = 10;  // exactly 0.1: neither occupied (> 0.1) nor free (< 0.1)
  EXPECT_FALSE(c.IsOccupied());
  EXPECT_FALSE(c.IsFreeOrUnknown());
  c.visits = 9;
  EXPECT_TRUE(c.IsOccupied());
  c.visits = 11;
  EXPECT_TRUE(c.IsFreeOrUnknown());
}

TEST(OccupancyGrid, CopiesShareTilesUntilWritten) {
  TilePool pool;
  OccupancyGrid a(pool, 0.05);
  a.EnsureWindow(WindowFor(a, -100, 100));
  for (int i = -90; i < 90; i += 3) a.AddVisit(i, i);
  const std::size_t tiles = a.TileCount();
  ASSERT_GT(tiles, 5U);
  EXPECT_EQ(pool.TilesInUse(), tiles);

  OccupancyGrid b(a);
  EXPECT_EQ(a.SharedTileCount(), tiles);
  EXPECT_EQ(b.SharedTileCount(), tiles);
  EXPECT_EQ(pool.TilesInUse(), tiles);  // nothing copied yet

  b.AddHit(0, 0, 0.0, 0.0);  // writes one tile of b
  EXPECT_EQ(pool.TilesInUse(), tiles + 1);
  EXPECT_EQ(b.SharedTileCount(), tiles - 1);
  EXPECT_NE(a.TileAt(0, 0), b.TileAt(0, 0));
  EXPECT_EQ(a.TileAt(-5, -5), b.TileAt(-5, -5));
  EXPECT_EQ(a.At(0, 0).hits, 0);  // the original is unchanged
  EXPECT_EQ(b.At(0, 0).hits, 1);

  b.AddVisit(1, 1);  // same tile, now owned by b alone: no further copy
  EXPECT_EQ(pool.TilesInUse(), tiles + 1);

  OccupancyGrid c(pool, 0.05);
  c = b;  // assignment shares too
  EXPECT_EQ(pool.TilesInUse(), tiles + 1);
}

TEST(OccupancyGrid, ReleasedTilesAreRecycled) {
  TilePool pool;
  {
    OccupancyGrid a(pool, 0.05);
    a.EnsureWindow(WindowFor(a, -40, 40));
    for (int i = -40; i < 40; ++i) a.AddVisit(i, 0);
    EXPECT_GT(pool.TilesInUse(), 0U);
  }
  EXPECT_EQ(pool.TilesInUse(), 0U);
  const std::size_t allocated = pool.TilesAllocated();
  OccupancyGrid b(pool, 0.05);
  b.EnsureWindow(WindowFor(b, -40, 40));
  for (int i = -40; i < 40; ++i) b.AddVisit(i, 0);
  EXPECT_EQ(pool.TilesAllocated(), allocated);  // reused, not allocated again
  EXPECT_EQ(b.At(-3, 0).visits, 1);             // recycled tiles come back zeroed
}

TEST(OccupancyGrid, WindowGrowsAndKeepsCells) {
  TilePool pool;
  OccupancyGrid g(pool, 0.05);
  g.EnsureWindow(WindowFor(g, -10, 10));
  g.AddHit(5, 5, 0.25, 0.25);
  g.EnsureWindow(OccupancyGrid::WindowCovering(g.window(), 900, 900, 1000, 1000));
  g.AddVisit(950, 950);
  EXPECT_EQ(g.At(5, 5).hits, 1);
  EXPECT_EQ(g.At(950, 950).visits, 1);
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  ASSERT_TRUE(g.KnownBounds(x0, y0, x1, y1));
  EXPECT_EQ(x0, 5);
  EXPECT_EQ(y1, 950);
}

TEST(OccupancyGrid, CountsSaturateKeepingTheRatio) {
  TilePool pool;
  OccupancyGrid g(pool, 0.05);
  g.EnsureWindow(WindowFor(g, -1, 1));
  for (int i = 0; i < 70000; ++i) {
    if (i % 4 == 0) {
      g.AddHit(0, 0, 0.0, 0.0);
    } else {
      g.AddVisit(0, 0);
    }
  }
  const Cell& c = g.At(0, 0);
  EXPECT_LT(c.visits, 65535);
  EXPECT_NEAR(static_cast<double>(c.hits) / c.visits, 0.25, 0.01);
}

TEST(ScanRegistration, RayClearsCellsAndMarksTheEndpoint) {
  TilePool pool;
  OccupancyGrid g(pool, 0.05);
  LaserScan scan;
  scan.max_range_m = 10.0F;
  ASSERT_TRUE(scan.PushBeam(0.0F, 1.0F));                  // hit at (1, 0)
  ASSERT_TRUE(scan.PushBeam(1.5707964F, kNoReturnRange));  // free up to max_urange along +y
  FilterConfig config;
  config.max_urange_m = 2.0;
  RegistrationBeams beams;
  PrepareRegistrationBeams(scan, ResolveRangeLimits(config, scan), true, false, 0.05, beams);
  ASSERT_EQ(beams.count, 2U);
  RegisterScan(g, beams, {0.0, 0.0, 0.0});
  EXPECT_EQ(g.At(20, 0).hits, 1);
  EXPECT_EQ(g.At(10, 0).visits, 1);
  EXPECT_EQ(g.At(10, 0).hits, 0);
  EXPECT_EQ(g.At(0, 30).visits, 1);  // cleared by the no-return beam
  EXPECT_EQ(g.At(0, 40).visits, 0);  // the end cell of a no-return beam is not touched
  EXPECT_EQ(g.At(0, 45).visits, 0);

  RegistrationBeams ignored;
  PrepareRegistrationBeams(scan, ResolveRangeLimits(config, scan), false, false, 0.05, ignored);
  EXPECT_EQ(ignored.count, 1U);
}

}  // namespace
}  // namespace doa::slam
