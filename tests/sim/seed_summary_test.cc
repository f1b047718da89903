#include "tools/agent-eval/seed_summary.h"

#include <gtest/gtest.h>

namespace doa::agent_eval {
namespace {

MethodResult MakeRun(const std::string& scenario, std::uint64_t seed, const std::string& method,
                     double ate_m, double detection = 0.0) {
  MethodResult r;
  r.scenario = scenario;
  r.seed = seed;
  r.method = method;
  r.ate_rmse_m = ate_m;
  r.detection_ratio = detection;
  return r;
}

TEST(SeedSummary, PoolsTheSeedsAsTheChangeOfTheMeanAte) {
  // Seed 1: +50 %, seed 2: −50 % of a larger off ATE → mean ATE 0.4 against off's 0.6: −33 %.
  const std::vector<MethodResult> results = {
      MakeRun("office", 1, "off", 0.2),    MakeRun("office", 1, "network", 0.3, 0.9),
      MakeRun("office", 2, "off", 1.0),    MakeRun("office", 2, "network", 0.5, 1.0),
      MakeRun("corridor", 1, "off", 10.0), MakeRun("corridor", 1, "network", 1.0, 0.5),
  };
  const std::vector<SeedSummary> rows = SummariseOverSeeds(results);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].scenario, "office");
  EXPECT_EQ(rows[0].seeds, 2u);
  EXPECT_NEAR(rows[0].mean_ate_m, 0.4, 1e-12);
  EXPECT_NEAR(rows[0].off_mean_ate_m, 0.6, 1e-12);
  EXPECT_NEAR(rows[0].mean_change_percent, -100.0 / 3.0, 1e-9);
  EXPECT_NEAR(rows[0].min_change_percent, -50.0, 1e-9);
  EXPECT_NEAR(rows[0].max_change_percent, 50.0, 1e-9);
  EXPECT_NEAR(rows[0].mean_detection, 0.95, 1e-12);
  EXPECT_EQ(rows[1].scenario, "corridor");
  EXPECT_NEAR(rows[1].mean_change_percent, -90.0, 1e-9);
}

TEST(SeedSummary, LeavesOutSeedsWithoutOffAndPrintsOnlyForSeveralSeeds) {
  const std::vector<MethodResult> one_seed = {MakeRun("office", 1, "off", 0.2),
                                              MakeRun("office", 1, "hessian", 0.4),
                                              MakeRun("office", 2, "hessian", 9.0)};
  const std::vector<SeedSummary> rows = SummariseOverSeeds(one_seed);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].seeds, 1u);  // seed 2 has no off run
  EXPECT_NEAR(rows[0].mean_change_percent, 100.0, 1e-9);
  EXPECT_EQ(FormatSeedSummary(rows), "");

  const std::vector<MethodResult> two_seeds = {
      MakeRun("office", 1, "off", 0.2), MakeRun("office", 1, "hessian", 0.4),
      MakeRun("office", 2, "off", 0.2), MakeRun("office", 2, "hessian", 0.1)};
  const std::string table = FormatSeedSummary(SummariseOverSeeds(two_seeds));
  EXPECT_NE(table.find("| office | hessian | 2 | 0.250 | 0.400 | 0.200 | +25.0 % | -50.0 % | "
                       "+100.0 % | – |"),
            std::string::npos)
      << table;
}

TEST(SeedSummary, CountsTheSeedsBelowOdometryAndKeepsTheWorstAte) {
  const std::vector<MethodResult> results = {
      MakeRun("corridor", 1, "off", 20.0),     MakeRun("corridor", 1, "odometry", 1.5),
      MakeRun("corridor", 1, "network", 0.3),  MakeRun("corridor", 2, "off", 30.0),
      MakeRun("corridor", 2, "odometry", 1.0), MakeRun("corridor", 2, "network", 1.2),
  };
  const std::vector<SeedSummary> rows = SummariseOverSeeds(results);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].method, "network");
  EXPECT_EQ(rows[1].seeds_with_odometry, 2u);
  EXPECT_EQ(rows[1].seeds_below_odometry, 1u);  // seed 2: 1.2 m is not below 1.0 m
  EXPECT_NEAR(rows[1].worst_ate_m, 1.2, 1e-12);
  const std::string table = FormatSeedSummary(rows);
  EXPECT_NE(table.find("| corridor | network | 2 | 0.750 | 1.200 | 25.000 | -97.0 % | -98.5 % | "
                       "-96.0 % | 1 / 2 | 0.000 |"),
            std::string::npos)
      << table;
}

TEST(SeedSummary, NoOffRunsGiveNoRows) {
  EXPECT_TRUE(SummariseOverSeeds({MakeRun("office", 1, "network", 0.2)}).empty());
}

}  // namespace
}  // namespace doa::agent_eval
