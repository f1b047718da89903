// common/command_line.h: the conventions every tool gets from doa::cli::Parse.
#include "common/command_line.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace doa::cli {
namespace {

struct Values {
  std::uint64_t count = 0;
  int offset = 0;
  double scale = 0.0;
  std::vector<std::uint64_t> seeds;
};

void AddOptions(CLI::App& app, Values& v) {
  app.add_option("--count", v.count, "unsigned");
  app.add_option("--offset", v.offset, "signed")->check(CLI::Range(-20, 20));
  app.add_option("--scale", v.scale, "real");
  app.add_option("--seeds", v.seeds, "list")->delimiter(',');
}

// The exit code Parse asks for (-1: go on), with what it printed.
struct Outcome {
  int code = -1;
  std::string out;
  std::string err;
};

Outcome ParseArgs(CLI::App& app, const std::vector<std::string>& args) {
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const std::optional<int> code = Parse(app, args);
  Outcome outcome;
  outcome.out = testing::internal::GetCapturedStdout();
  outcome.err = testing::internal::GetCapturedStderr();
  outcome.code = code.value_or(-1);
  return outcome;
}

Outcome ParseArgs(const std::vector<std::string>& args, Values& v) {
  CLI::App app{"A test tool.", "tool"};
  AddOptions(app, v);
  return ParseArgs(app, args);
}

TEST(CommandLineTest, IntegersAreDecimalAndUnsignedOnesHaveNoSign) {
  Values v;
  EXPECT_EQ(ParseArgs({"--count", "010", "--offset", "-3"}, v).code, -1);
  EXPECT_EQ(v.count, 10U);  // not octal
  EXPECT_EQ(v.offset, -3);
  for (const char* bad : {"-1", "0x10", "1.5", "12abc", "", "99999999999999999999"}) {
    Values w;
    const Outcome outcome = ParseArgs({"--count", bad}, w);
    EXPECT_EQ(outcome.code, 2) << bad;
    EXPECT_NE(outcome.err.find("--count"), std::string::npos) << outcome.err;
    EXPECT_NE(outcome.err.find("run 'tool --help' for the options"), std::string::npos);
  }
  // The range check sees the decimal value: 010 is 10, inside [-20, 20]; 030 is 30.
  EXPECT_EQ(ParseArgs({"--offset", "010"}, v).code, -1);
  EXPECT_EQ(v.offset, 10);
  EXPECT_EQ(ParseArgs({"--offset", "030"}, v).code, 2);
}

TEST(CommandLineTest, RealsAreFiniteDecimalsReadExactly) {
  Values v;
  EXPECT_EQ(ParseArgs({"--scale", "0.001"}, v).code, -1);
  EXPECT_EQ(v.scale, 0.001);  // the nearest double, as std::from_chars reads it
  EXPECT_EQ(ParseArgs({"--scale", "-2.5e-3"}, v).code, -1);
  EXPECT_EQ(v.scale, -2.5e-3);
  for (const char* bad : {"inf", "nan", "1e400", "0x1p3", "1.5m", "abc"}) {
    Values w;
    const Outcome outcome = ParseArgs({"--scale", bad}, w);
    EXPECT_EQ(outcome.code, 2) << bad;
    EXPECT_NE(outcome.err.find("--scale"), std::string::npos) << outcome.err;
  }
}

TEST(CommandLineTest, ListsAreCheckedPerItemAndARepeatedOptionKeepsItsLastValue) {
  Values v;
  EXPECT_EQ(ParseArgs({"--seeds", "1,2,3", "--count", "4", "--count", "5"}, v).code, -1);
  EXPECT_EQ(v.seeds, (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_EQ(v.count, 5U);
  Values w;
  EXPECT_EQ(ParseArgs({"--seeds", "1,-2"}, w).code, 2);
}

TEST(CommandLineTest, HelpExitsZeroAndAnUnknownFlagTwoNamingIt) {
  Values v;
  const Outcome help = ParseArgs({"--help"}, v);
  EXPECT_EQ(help.code, 0);
  EXPECT_EQ(help.out.rfind("Usage: tool [OPTIONS]", 0), 0U) << help.out;
  EXPECT_NE(help.out.find("A test tool."), std::string::npos);
  EXPECT_NE(help.out.find("--count"), std::string::npos);
  const Outcome bad = ParseArgs({"--bogus", "1"}, v);
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.err.rfind("tool: ", 0), 0U) << bad.err;
  EXPECT_NE(bad.err.find("--bogus"), std::string::npos) << bad.err;
}

TEST(CommandLineTest, ASubcommandHasItsOwnHelpAndItsNameInErrors) {
  CLI::App app{"A tool of subcommands.", "tool"};
  app.require_subcommand(1);
  Values v;
  CLI::App* run = app.add_subcommand("run", "runs it");
  AddOptions(*run, v);
  std::string out_dir;
  run->add_option("--out", out_dir, "where")->required();
  const Outcome help = ParseArgs(app, {"run", "--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_EQ(help.out.rfind("Usage: tool run [OPTIONS]", 0), 0U) << help.out;
  const Outcome missing = ParseArgs(app, {"run", "--count", "2"});
  EXPECT_EQ(missing.code, 2);
  EXPECT_EQ(missing.err.rfind("tool run: ", 0), 0U) << missing.err;
  EXPECT_NE(missing.err.find("--out"), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("run 'tool run --help'"), std::string::npos) << missing.err;
  // A mistyped flag is named even when a required option is missing too.
  const Outcome unknown = ParseArgs(app, {"run", "--no-such-flag"});
  EXPECT_EQ(unknown.code, 2);
  EXPECT_EQ(unknown.err.rfind("tool run: unknown argument --no-such-flag\n", 0), 0U) << unknown.err;
  CLI::App bare{"", "tool"};
  bare.require_subcommand(1);
  bare.add_subcommand("run", "");
  const Outcome no_subcommand = ParseArgs(bare, {"--no-such-flag"});
  EXPECT_EQ(no_subcommand.code, 2);
  EXPECT_NE(no_subcommand.err.find("--no-such-flag"), std::string::npos) << no_subcommand.err;
}

TEST(CommandLineTest, UsageFormsComeFirstInTheShapeHelp2manReads) {
  CLI::App app{"Does things.", "tool"};
  SetUsage(app, {"tool [--config FILE]", "tool --check-config FILE"});
  std::string config;
  app.add_option("--config", config, "the configuration");
  testing::internal::CaptureStdout();
  EXPECT_EQ(Parse(app, std::vector<std::string>{"--help"}), std::optional<int>(0));
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_EQ(
      out.rfind("Usage: tool [--config FILE]\n  or:  tool --check-config FILE\n\nDoes things.\n",
                0),
      0U)
      << out;
}

TEST(CommandLineTest, UsageErrorNamesTheSubcommand) {
  CLI::App app{"", "tool"};
  CLI::App* sub = app.add_subcommand("check", "");
  testing::internal::CaptureStderr();
  EXPECT_EQ(UsageError(*sub, "--scenario is required"), 2);
  EXPECT_EQ(testing::internal::GetCapturedStderr(),
            "tool check: --scenario is required\nrun 'tool check --help' for the options\n");
}

}  // namespace
}  // namespace doa::cli
