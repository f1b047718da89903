#include "daemon/run_store.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "daemon/map_store.h"
#include "daemon/resume_state.h"
#include "temp_dir.h"

namespace doa::daemon {
namespace {

namespace fs = std::filesystem;

TEST(RunStore, EachStartGetsItsOwnFolderAndLatestPointsAtIt) {
  testing::TempDir dir;
  for (std::uint64_t expected = 1; expected <= 3; ++expected) {
    Result<RunStore> store = RunStore::Open(dir.path());
    ASSERT_TRUE(store.ok()) << store.error().message;
    EXPECT_EQ(store->run_id(), expected);
    EXPECT_TRUE(fs::is_directory(store->run_dir()));
    EXPECT_EQ(fs::read_symlink(dir.File("latest")).string(), "runs/" + store->RunName(expected));
  }
}

TEST(RunStore, ResumesOnlyAfterAnUncleanStopFromTheNewestSavedState) {
  testing::TempDir dir;
  {
    Result<RunStore> first = RunStore::Open(dir.path());  // 1: saved, then crashed
    ASSERT_TRUE(first.ok());
    std::ofstream(first->run_dir() + "/resume.state") << "x";
  }
  {
    Result<RunStore> second = RunStore::Open(dir.path());  // 2: crashed before its first save
    ASSERT_TRUE(second.ok());
    EXPECT_EQ(second->ResumableRun(), std::optional<std::uint64_t>(1));
  }
  Result<RunStore> third = RunStore::Open(dir.path());
  ASSERT_TRUE(third.ok());
  EXPECT_EQ(third->ResumableRun(), std::optional<std::uint64_t>(1)) << "run 2 saved nothing";
  std::ofstream(third->run_dir() + "/resume.state") << "x";
  ASSERT_TRUE(third->MarkCleanStop("signal Terminated").ok());
  Result<RunStore> fourth = RunStore::Open(dir.path());
  ASSERT_TRUE(fourth.ok());
  EXPECT_EQ(fourth->ResumableRun(), std::nullopt) << "after a clean stop: a new map";
}

TEST(RunStore, PruneKeepsTheNewestAndTheOneResumedFrom) {
  testing::TempDir dir;
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(RunStore::Open(dir.path()).ok());
  Result<RunStore> store = RunStore::Open(dir.path());  // run 6
  ASSERT_TRUE(store.ok());
  EXPECT_EQ(store->Prune(3, std::uint64_t{2}), 3U);
  std::vector<std::string> left;
  for (const auto& entry : fs::directory_iterator(dir.File("runs"))) {
    left.push_back(entry.path().filename().string());
  }
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"000002", "000005", "000006"}));
}

TEST(ResumeState, RoundTripsEveryCellAndRejectsDamage) {
  slam::TilePool pool;
  slam::OccupancyGrid grid(pool, 0.05);
  grid.EnsureWindow(slam::OccupancyGrid::WindowCovering(grid.window(), -40, -3, 70, 33));
  grid.AddHit(-37, 5, -1.851, 0.252);
  grid.AddVisitsAlongRay(-37, 5, 60, 30);
  grid.AddHit(60, 30, 3.0, 1.5);
  const GridTiles tiles = CopyGridTiles(grid);
  ASSERT_GT(tiles.tile_count, 3U);
  const ResumePoint point{{1.25, -0.5, 3.0}, 1'700'000'000'123'456'789, 77};
  Result<std::string> bytes = EncodeResumeState(tiles, point);
  ASSERT_TRUE(bytes.ok()) << bytes.error().message;
  Result<ResumeState> back = DecodeResumeState(*bytes, "test.state");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->point.map_pose, point.map_pose);
  EXPECT_EQ(back->point.stamp_ns, point.stamp_ns);
  EXPECT_EQ(back->point.readings, 77U);
  for (int iy = -5; iy < 40; ++iy) {
    for (int ix = -45; ix < 75; ++ix) {
      const slam::Cell& a = grid.At(ix, iy);
      const slam::Cell& b = back->grid->At(ix, iy);
      ASSERT_EQ(a.hits, b.hits) << ix << "," << iy;
      ASSERT_EQ(a.visits, b.visits) << ix << "," << iy;
      ASSERT_EQ(a.mean_dx, b.mean_dx);
      ASSERT_EQ(a.mean_dy, b.mean_dy);
    }
  }
  std::string torn = *bytes;
  torn.resize(torn.size() - 10);
  EXPECT_NE(DecodeResumeState(torn, "s").error().message.find("truncated"), std::string::npos);
  std::string flipped = *bytes;
  flipped[flipped.size() - 5] ^= 0x40;
  EXPECT_NE(DecodeResumeState(flipped, "s").error().message.find("payload_crc32"),
            std::string::npos);
  std::string huge = *bytes;
  huge[12] = '\xff';
  huge[13] = '\xff';
  huge[14] = '\xff';
  EXPECT_NE(DecodeResumeState(huge, "s").error().message.find("tile_count"), std::string::npos);
}

TEST(SaveMapPath, OnlyPlainNamesInsideTheStateDirectory) {
  testing::TempDir dir;
  fs::create_directories(dir.File("maps"));
  fs::create_symlink("/tmp", dir.File("out"));
  EXPECT_EQ(*ResolveSaveMapPath(dir.path(), "office"), dir.File("office"));
  EXPECT_EQ(*ResolveSaveMapPath(dir.path(), "office.yaml"), dir.File("office"));
  EXPECT_EQ(*ResolveSaveMapPath(dir.path(), "maps/office"), dir.File("maps/office"));
  EXPECT_EQ(*ResolveSaveMapPath(dir.path(), dir.File("maps/a-1_b.c")), dir.File("maps/a-1_b.c"));
  for (const std::string bad : {"../x", "/etc/passwd", "maps/../../x", ".hidden", "out/x",
                                "nowhere/x", "a b", "", "x\\ny", "maps/"}) {
    EXPECT_FALSE(ResolveSaveMapPath(dir.path(), bad).ok()) << bad;
  }
}

}  // namespace
}  // namespace doa::daemon
