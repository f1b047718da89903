#include "nn/train/recorded_states.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

namespace doa::train {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("doa-states-" + std::to_string(getpid()) + "-" + name))
      .string();
}

TEST(RecordedStatesTest, RoundTripsBitExactly) {
  std::mt19937 prng(42);
  std::normal_distribution<float> value(0.0F, 3.0F);
  std::vector<RecordedState> states(7);
  for (std::size_t i = 0; i < states.size(); ++i) {
    for (float& v : states[i].observation.previous.values) v = value(prng);
    for (float& v : states[i].observation.current.values) v = value(prng);
    states[i].degenerate = i % 3 == 0;
  }
  const std::string path = TempPath("roundtrip.bin");
  ASSERT_TRUE(WriteRecordedStates(path, states).ok());
  auto back = ReadRecordedStates(path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->size(), states.size());
  for (std::size_t i = 0; i < states.size(); ++i) {
    EXPECT_EQ((*back)[i].observation.previous.values, states[i].observation.previous.values);
    EXPECT_EQ((*back)[i].observation.current.values, states[i].observation.current.values);
    EXPECT_EQ((*back)[i].degenerate, states[i].degenerate);
  }
  std::filesystem::remove(path);
}

TEST(RecordedStatesTest, RejectsATruncatedFileAndABadMagic) {
  std::vector<RecordedState> states(2);
  const std::string path = TempPath("truncated.bin");
  ASSERT_TRUE(WriteRecordedStates(path, states).ok());
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 1);
  auto truncated = ReadRecordedStates(path);
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.error().message.find("count says 2"), std::string::npos)
      << truncated.error().message;
  std::ofstream(path, std::ios::trunc) << "NOTSTATE....";
  auto magic = ReadRecordedStates(path);
  ASSERT_FALSE(magic.ok());
  EXPECT_NE(magic.error().message.find("DOASTAT1"), std::string::npos);
  std::filesystem::remove(path);
  EXPECT_FALSE(ReadRecordedStates(path).ok());
}

}  // namespace
}  // namespace doa::train
