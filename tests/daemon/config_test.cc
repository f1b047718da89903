#include "daemon/config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "common/source_paths.h"
#include "slam/filter_config_toml.h"

namespace doa::daemon {
namespace {

const std::string kConfigDir = std::string(doa::SourceDirectory()) + "/config";

std::string ReadText(const std::string& path) {
  std::ifstream file(path);
  std::stringstream buffer;
  buffer << file.rdbuf();
  return buffer.str();
}

// The error message of a text that must not parse.
std::string ErrorOf(const std::string& text) {
  Result<DaemonConfig> config = ParseConfig(text, "test.toml");
  if (config.ok()) return "<parsed>";
  return config.error().message;
}

void ExpectSameFilter(const slam::FilterConfig& a, const slam::FilterConfig& b) {
  // Every field, as text: a failure shows the lines that differ.
  EXPECT_EQ(slam::FormatFilterConfigToml(a), slam::FormatFilterConfigToml(b));
}

TEST(Config, EveryShippedFileLoads) {
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kConfigDir)) {
    if (entry.path().extension() != ".toml") continue;
    ++files;
    Result<DaemonConfig> config = LoadConfig(entry.path().string());
    EXPECT_TRUE(config.ok()) << entry.path() << ": " << config.error().message;
  }
  EXPECT_GE(files, 2U);
}

// The shipped file lists every key with its default: loading it must give exactly what an
// empty file gives.
TEST(Config, ShippedFileStatesTheDefaults) {
  Result<DaemonConfig> shipped = LoadConfig(kConfigDir + "/doa-slamd.toml");
  ASSERT_TRUE(shipped.ok()) << shipped.error().message;
  Result<DaemonConfig> empty = ParseConfig("", "empty.toml");
  ASSERT_TRUE(empty.ok()) << empty.error().message;
  EXPECT_EQ(shipped->lidar, empty->lidar);
  EXPECT_EQ(shipped->odometry, empty->odometry);
  EXPECT_EQ(shipped->sync, empty->sync);
  EXPECT_EQ(shipped->queues, empty->queues);
  EXPECT_EQ(shipped->doa, empty->doa);
  EXPECT_EQ(shipped->output, empty->output);
  EXPECT_EQ(shipped->control, empty->control);
  EXPECT_EQ(shipped->realtime, empty->realtime);
  EXPECT_EQ(shipped->liveview, empty->liveview);
  EXPECT_EQ(shipped->record, empty->record);
  EXPECT_EQ(shipped->seed, empty->seed);
  EXPECT_EQ(shipped->log_level, empty->log_level);
  EXPECT_EQ(shipped->watchdog_fraction, empty->watchdog_fraction);
  EXPECT_EQ(shipped->shutdown_timeout_s, empty->shutdown_timeout_s);
  ExpectSameFilter(shipped->filter, empty->filter);
}

// Each `key = value` line of the shipped file is preceded by a comment block whose
// "# Default: X" repeats the value.
TEST(Config, ShippedFileHasADefaultLinePerKey) {
  std::istringstream lines(ReadText(kConfigDir + "/doa-slamd.toml"));
  std::string line;
  std::string pending_default;
  int line_number = 0;
  int keys = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    if (line.rfind("# Default: ", 0) == 0) {
      pending_default = line.substr(11);
    } else if (!line.empty() && line[0] != '#' && line[0] != '[') {
      const std::size_t equals = line.find(" = ");
      ASSERT_NE(equals, std::string::npos) << "line " << line_number << ": " << line;
      EXPECT_EQ(line.substr(equals + 3), pending_default)
          << "line " << line_number << " (" << line.substr(0, equals) << ") has no matching "
          << "# Default: line";
      pending_default.clear();
      ++keys;
    }
  }
  EXPECT_GT(keys, 60);
}

TEST(Config, UnknownKeysAreRejectedWithNameAndLine) {
  EXPECT_EQ(ErrorOf("[lidar]\nsource = \"fd\"\nbuad = 9600\n"),
            "test.toml:3: unknown key lidar.buad");
  EXPECT_EQ(ErrorOf("[lidars]\nsource = \"fd\"\n"), "test.toml:1: unknown key lidars");
  EXPECT_EQ(ErrorOf("[realtime.slam]\npolicy = \"fifo\"\npriority = 10\npin = 2\n"),
            "test.toml:4: unknown key realtime.slam.pin");
  // The filter's own tables: same message shape, line found from the key it names.
  EXPECT_EQ(ErrorOf("[slam]\nparticles = 30\n\n[slam.matcher]\nsigmaa = 0.1\n"),
            "test.toml:5: unknown key slam.matcher.sigmaa");
}

TEST(Config, ValuesAreCheckedForTypeAndRange) {
  EXPECT_EQ(ErrorOf("[lidar]\nbaud = 0\n"),
            "test.toml:2: lidar.baud = 0 is out of range [1200, 4000000]");
  EXPECT_EQ(ErrorOf("[lidar]\nclockwise = \"yes\"\n"),
            "test.toml:2: lidar.clockwise: expected true or false");
  EXPECT_EQ(ErrorOf("[queues]\nscan_full = \"drop-random\"\n"),
            "test.toml:2: queues.scan_full: \"drop-random\" is not one of: drop-oldest, "
            "drop-newest");
  EXPECT_EQ(ErrorOf("[output]\nstatus_period_s = \"1\"\n"),
            "test.toml:2: output.status_period_s: expected a number");
  EXPECT_EQ(ErrorOf("[lidar]\nmin_range_m = 2.0\nmax_range_m = 1.0\n"),
            "test.toml:3: lidar.max_range_m: must be larger than min_range_m");
  EXPECT_EQ(ErrorOf("[odometry]\nsource = \"candump\"\n"),
            "test.toml: odometry.candump_path: must be set when source = \"candump\"");
  EXPECT_EQ(ErrorOf("[realtime.lidar]\npolicy = \"fifo\"\npriority = 0\n"),
            "test.toml:3: realtime.lidar.priority: must be 1..99 for \"fifo\"");
  EXPECT_EQ(ErrorOf("[lidar]\nsilence_timeout_s = nan\n"),
            "test.toml:2: lidar.silence_timeout_s = nan is out of range [0.05, 60]");
  const std::string slam_range = ErrorOf("[slam]\nparticles = 0\n");
  EXPECT_EQ(slam_range.rfind("test.toml:2: slam.particles", 0), 0U) << slam_range;
  const std::string slam_type = ErrorOf("[slam.motion]\nsrr = \"x\"\n");
  EXPECT_EQ(slam_type.rfind("test.toml:2: slam.motion.srr", 0), 0U) << slam_type;
}

TEST(Config, SyntaxErrorsNameTheLine) {
  const std::string message = ErrorOf("[lidar]\nsource = \n");
  EXPECT_EQ(message.rfind("test.toml:2:", 0), 0U) << message;
}

TEST(Config, ReadsValues) {
  Result<DaemonConfig> config = ParseConfig(
      "[lidar]\nsource = \"fd\"\ndevice = \"/dev/pts/3\"\nmax_range_m = 12\n"
      "[odometry]\nsource = \"candump\"\ncandump_path = \"odom.candump\"\n"
      "candump_pace = \"as-fast-as-possible\"\n"
      "[slam]\nparticles = 12\n[slam.laser]\nmount_x_m = 0.1\n"
      "[doa]\nsource = \"hessian\"\n[output]\nsocket_mode = 0o600\n"
      "[realtime.io]\npolicy = \"other\"\npriority = 0\ncpu = -1\n[daemon]\nseed = 7\n",
      "test.toml");
  ASSERT_TRUE(config.ok()) << config.error().message;
  EXPECT_EQ(config->lidar.source, "fd");
  EXPECT_EQ(config->lidar.device, "/dev/pts/3");
  EXPECT_FLOAT_EQ(config->lidar.max_range_m, 12.0F);
  EXPECT_EQ(config->odometry.candump_pace, "as-fast-as-possible");
  EXPECT_EQ(config->filter.particles, 12);
  EXPECT_DOUBLE_EQ(config->filter.laser_mount.x_m, 0.1);
  EXPECT_EQ(config->doa.source, "hessian");
  EXPECT_EQ(config->output.socket_mode, 0600);
  EXPECT_EQ(config->realtime.io.cpu, -1);
  EXPECT_EQ(config->seed, 7U);
}

TEST(Config, MissingFileIsAnError) {
  Result<DaemonConfig> config = LoadConfig("/nonexistent/doa-slamd.toml");
  ASSERT_FALSE(config.ok());
  EXPECT_NE(config.error().message.find("/nonexistent/doa-slamd.toml"), std::string::npos);
}

}  // namespace
}  // namespace doa::daemon
