#include "daemon/map_saver.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <utility>
#include <vector>

#include "temp_dir.h"

namespace doa::daemon {
namespace {

constexpr std::int64_t kSecond = 1'000'000'000;

std::shared_ptr<const MapSnapshot> Snapshot(std::uint64_t request) {
  auto snapshot = std::make_shared<MapSnapshot>();
  snapshot->request = request;
  snapshot->image.width = 4;
  snapshot->image.height = 3;
  snapshot->image.resolution_m = 0.05;
  snapshot->image.pixels.assign(12, 205);
  return snapshot;
}

struct Fixture {
  testing::TempDir dir;
  std::string run_dir = dir.File("run");
  std::optional<MapStore> store;
  DiskWriter disk{4};
  std::vector<std::pair<ControlServer::ClientId, std::string>> replies;
  std::optional<MapSaver> saver;

  Fixture() {
    std::filesystem::create_directories(run_dir);
    Result<MapStore> opened = MapStore::Open(run_dir, "map");
    EXPECT_TRUE(opened.ok());
    store.emplace(std::move(*opened));
    MapSaverOptions options;
    options.state_dir = dir.path();
    options.run_dir = run_dir;
    options.save_map_min_interval_s = 1.0;
    options.max_pending_saves = 2;
    saver.emplace(options, *store, disk,
                  [this](ControlServer::ClientId client, std::string_view line) {
                    replies.emplace_back(client, std::string(line));
                  });
  }
};

TEST(MapSaverTest, RequestsAreRefusedOutsideTheStateDirAboveTheRateAndThePendingBound) {
  Fixture f;
  int asked = 0;
  const auto ask = [&] { return static_cast<std::uint64_t>(++asked); };
  std::optional<std::string> outside = f.saver->Request(1, "../elsewhere", kSecond, ask);
  ASSERT_TRUE(outside.has_value());
  EXPECT_EQ(outside->rfind("error ", 0), 0U) << *outside;
  EXPECT_EQ(asked, 0);  // no snapshot for a refused request
  EXPECT_FALSE(f.saver->Request(1, "a", kSecond, ask).has_value());
  std::optional<std::string> fast = f.saver->Request(2, "b", kSecond + 1, ask);
  ASSERT_TRUE(fast.has_value());
  EXPECT_NE(fast->find("at most one per 1.0 s"), std::string::npos) << *fast;
  EXPECT_FALSE(f.saver->Request(2, "b", 3 * kSecond, ask).has_value());
  std::optional<std::string> full = f.saver->Request(3, "c", 5 * kSecond, ask);
  ASSERT_TRUE(full.has_value());
  EXPECT_NE(full->find("2 saves pending"), std::string::npos) << *full;
  EXPECT_EQ(f.saver->save_map_refused(), 3U);
  EXPECT_EQ(asked, 2);
}

TEST(MapSaverTest, ARequestIsWrittenFromTheSnapshotAnsweringIt) {
  Fixture f;
  ASSERT_FALSE(f.saver->Request(7, "mine", kSecond, [] { return std::uint64_t{5}; }));
  f.saver->Serve(Snapshot(4));  // older than the request: not this one
  f.disk.WaitIdle();
  f.saver->CollectDone();
  EXPECT_TRUE(f.replies.empty());
  f.saver->Serve(Snapshot(5));
  f.disk.WaitIdle();
  f.saver->CollectDone();
  ASSERT_EQ(f.replies.size(), 1U);
  EXPECT_EQ(f.replies[0].first, 7U);
  EXPECT_EQ(f.replies[0].second.rfind("ok saved=", 0), 0U) << f.replies[0].second;
  EXPECT_TRUE(std::filesystem::exists(f.dir.File("mine.yaml")));
}

TEST(MapSaverTest, ThePeriodicSaveWritesTheRunAndIsCounted) {
  Fixture f;
  EXPECT_FALSE(f.saver->periodic_pending());
  f.saver->RequestPeriodic(3);
  EXPECT_TRUE(f.saver->periodic_pending());
  f.saver->Serve(Snapshot(3));
  EXPECT_FALSE(f.saver->periodic_pending());
  f.disk.WaitIdle();
  f.saver->CollectDone();
  EXPECT_EQ(f.saver->maps_saved(), 1U);
  EXPECT_EQ(f.saver->map_generation(), f.store->generation());
  EXPECT_TRUE(std::filesystem::exists(f.run_dir + "/map.yaml"));
  EXPECT_TRUE(std::filesystem::exists(f.run_dir + "/trajectory.tum"));
  // At exit: the waiting requests get the last map, then the run is saved on this thread.
  ASSERT_FALSE(f.saver->Request(1, "last", kSecond, [] { return std::uint64_t{99}; }));
  f.saver->Flush(Snapshot(10));
  ASSERT_EQ(f.replies.size(), 1U);
  EXPECT_TRUE(f.saver->SaveFinal(*Snapshot(10)).ok());
  EXPECT_EQ(f.saver->maps_saved(), 2U);
  EXPECT_EQ(f.saver->save_failures(), 0U);
}

}  // namespace
}  // namespace doa::daemon
