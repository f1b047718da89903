#include "common/comma_list.h"

#include <gtest/gtest.h>

namespace doa {
namespace {

TEST(SplitCommaList, ItemsBetweenCommasWithoutEmptyOnes) {
  EXPECT_EQ(SplitCommaList("a,bb,c"), (std::vector<std::string>{"a", "bb", "c"}));
  EXPECT_EQ(SplitCommaList(",a,,b,"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(SplitCommaList("single"), (std::vector<std::string>{"single"}));
  EXPECT_TRUE(SplitCommaList("").empty());
  EXPECT_TRUE(SplitCommaList(",,").empty());
}

}  // namespace
}  // namespace doa
