#include "daemon/map_store.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "temp_dir.h"

namespace doa::daemon {
namespace {

slam::MapImage SmallMap(int width, int height, std::uint8_t fill) {
  slam::MapImage image;
  image.width = width;
  image.height = height;
  image.resolution_m = 0.05;
  image.origin_x_m = -1.5;
  image.origin_y_m = -2.25;
  image.pixels.assign(static_cast<std::size_t>(width * height), fill);
  image.pixels[0] = 0;
  return image;
}

std::size_t CountFiles(const std::string& directory) {
  std::size_t count = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(directory)) ++count;
  return count;
}

TEST(MapStore, SavesALoadablePairAndReplacesGenerations) {
  testing::TempDir dir;
  Result<MapStore> store = MapStore::Open(dir.path(), "map");
  ASSERT_TRUE(store.ok()) << store.error().message;
  Result<std::string> first = store->Save(SmallMap(4, 3, 254));
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_EQ(*first, dir.File("map.yaml"));
  Result<std::string> second = store->Save(SmallMap(5, 2, 205));
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(store->generation(), 2U);
  EXPECT_EQ(CountFiles(dir.path()), 2U) << "the first generation's PGM must be removed";

  Result<slam::MapImage> loaded = LoadMap(dir.File("map.yaml"));
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->width, 5);
  EXPECT_EQ(loaded->height, 2);
  EXPECT_DOUBLE_EQ(loaded->resolution_m, 0.05);
  EXPECT_DOUBLE_EQ(loaded->origin_x_m, -1.5);
  EXPECT_DOUBLE_EQ(loaded->origin_y_m, -2.25);
  EXPECT_EQ(loaded->pixels, SmallMap(5, 2, 205).pixels);
}

TEST(MapStore, ReopenContinuesNumberingAndRemovesOrphans) {
  testing::TempDir dir;
  {
    Result<MapStore> store = MapStore::Open(dir.path(), "map");
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE(store->Save(SmallMap(2, 2, 254)).ok());
  }
  // A save killed after its PGM but before the YAML commit, and a torn temp file.
  std::ofstream(dir.File("map-000007.pgm")) << "P5\n2 2\n255\nxx";
  std::ofstream(dir.File("map.yaml.tmp.12345")) << "image: map-000007.pgm\n";
  Result<MapStore> store = MapStore::Open(dir.path(), "map");
  ASSERT_TRUE(store.ok());
  EXPECT_FALSE(std::filesystem::exists(dir.File("map-000007.pgm")));
  EXPECT_FALSE(std::filesystem::exists(dir.File("map.yaml.tmp.12345")));
  EXPECT_TRUE(LoadMap(dir.File("map.yaml")).ok());
  ASSERT_TRUE(store->Save(SmallMap(3, 3, 254)).ok());
  EXPECT_EQ(store->generation(), 8U);
  EXPECT_TRUE(LoadMap(dir.File("map.yaml")).ok());
}

TEST(MapStore, SaveMapPairWritesStemFiles) {
  testing::TempDir dir;
  Result<std::string> saved = SaveMapPair(dir.File("office.yaml"), SmallMap(3, 2, 254));
  ASSERT_TRUE(saved.ok()) << saved.error().message;
  EXPECT_EQ(*saved, dir.File("office.yaml"));
  EXPECT_TRUE(std::filesystem::exists(dir.File("office.pgm")));
  EXPECT_TRUE(LoadMap(*saved).ok());
}

TEST(MapStore, LoadRejectsTornAndMalformedFiles) {
  testing::TempDir dir;
  ASSERT_TRUE(SaveMapPair(dir.File("m"), SmallMap(4, 4, 254)).ok());
  // Truncate the PGM: the pixel count no longer matches the header.
  std::filesystem::resize_file(dir.File("m.pgm"),
                               std::filesystem::file_size(dir.File("m.pgm")) - 3);
  Result<slam::MapImage> torn = LoadMap(dir.File("m.yaml"));
  ASSERT_FALSE(torn.ok());
  EXPECT_NE(torn.error().message.find("truncated"), std::string::npos) << torn.error().message;

  std::ofstream(dir.File("bad.yaml")) << "image: m.pgm\nresolution: fast\norigin: [0, 0, 0]\n";
  Result<slam::MapImage> bad = LoadMap(dir.File("bad.yaml"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("bad.yaml:2"), std::string::npos) << bad.error().message;
  std::ofstream(dir.File("origin.yaml")) << "image: m.pgm\nresolution: 0.05\norigin: [0, 0]\n";
  EXPECT_FALSE(LoadMap(dir.File("origin.yaml")).ok());
  EXPECT_FALSE(LoadMap(dir.File("missing.yaml")).ok());
}

}  // namespace
}  // namespace doa::daemon
