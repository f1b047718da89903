#include "drivers/m10p/m10p_index.h"

#include <gtest/gtest.h>

#include <string>

namespace doa::m10p {
namespace {

TEST(M10pIndexTest, FormatThenParseRoundTrips) {
  const std::vector<PacketRecord> records = {{0, 5'000}, {158, 8'472}, {316, 8'472}};
  const std::string text = FormatM10pIndex(records);
  EXPECT_EQ(text, "# offset_bytes stamp_ns\n0 5000\n158 8472\n316 8472\n");
  const auto parsed = ParseM10pIndex(text, "m10p.index");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  EXPECT_EQ(*parsed, records);
}

TEST(M10pIndexTest, ErrorsNameTheLine) {
  const auto not_increasing = ParseM10pIndex("# h\n0 10\n0 20\n", "m10p.index");
  ASSERT_FALSE(not_increasing.ok());
  EXPECT_EQ(not_increasing.error().message.rfind("m10p.index:3: offset_bytes", 0), 0U)
      << not_increasing.error().message;
  const auto decreasing = ParseM10pIndex("0 10\n10 5\n", "x");
  ASSERT_FALSE(decreasing.ok());
  EXPECT_NE(decreasing.error().message.find("x:2: stamp_ns 5 decreases"), std::string::npos);
  EXPECT_FALSE(ParseM10pIndex("0\n", "x").ok());
  EXPECT_FALSE(ParseM10pIndex("0 1.5\n", "x").ok());
  EXPECT_FALSE(ParseM10pIndex("-1 5\n", "x").ok());
}

TEST(M10pStreamWriterTest, WritesTheIndexOfEveryPacket) {
  M10pStreamWriter writer({});
  std::vector<std::uint8_t> bytes;
  std::vector<PacketRecord> records;
  for (int i = 0; i < 24; ++i) records.push_back(writer.AppendPacket({}, bytes));
  EXPECT_EQ(writer.packets_written(), 24U);
  EXPECT_EQ(bytes.size(), 20U * 24U + 2U * 1667U);
  EXPECT_EQ(records[0].offset_bytes, 0U);
  for (std::size_t i = 1; i < records.size(); ++i) {
    EXPECT_GT(records[i].offset_bytes, records[i - 1].offset_bytes);
    EXPECT_GT(records[i].stamp_ns, records[i - 1].stamp_ns);
    EXPECT_EQ(bytes[records[i].offset_bytes], kHeader0);
  }
}

}  // namespace
}  // namespace doa::m10p
