// One operating point (issue 22): the shipped weights (nn/models) were trained at the [slam]
// settings the robot runs (config/doa-slamd.toml, which states slam::OperatingPoint()). The
// trainer records the settings of every run (operating-point.toml); make train copies the
// shipped run's record into nn/models. Change config/doa-slamd.toml's [slam] without retraining
// and this test fails, naming the lines that differ.
#include "slam/operating_point.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "common/source_paths.h"
#include "slam/filter_config_toml.h"

namespace doa::slam {
namespace {

TEST(OperatingPoint, TheShippedWeightsWereTrainedAtTheShippedSettings) {
  const std::string record = std::string(SourceDirectory()) + "/nn/models/operating-point.toml";
  ASSERT_TRUE(std::filesystem::exists(record))
      << record << " is missing: nn/models must say at which [slam] settings its weights were "
      << "trained (make train writes it)";
  Result<FilterConfig> trained = LoadOperatingPoint(record);
  ASSERT_TRUE(trained.ok()) << trained.error().message;
  Result<FilterConfig> shipped = LoadOperatingPoint(ShippedConfigPath());
  ASSERT_TRUE(shipped.ok()) << shipped.error().message;
  // The lidar mount is the robot's calibration, not the agent's: the simulator has its own.
  FilterConfig trained_settings = *trained;
  trained_settings.laser_mount = shipped->laser_mount;
  trained_settings.keep_trajectory = shipped->keep_trajectory;
  trained_settings.worker_threads = shipped->worker_threads;
  EXPECT_EQ(FormatFilterConfigToml(trained_settings), FormatFilterConfigToml(*shipped))
      << "retrain the agent (make train) or restore config/doa-slamd.toml's [slam]";
}

TEST(OperatingPoint, TheShippedFileStatesTheOperatingPoint) {
  Result<FilterConfig> shipped = LoadOperatingPoint(ShippedConfigPath());
  ASSERT_TRUE(shipped.ok()) << shipped.error().message;
  EXPECT_EQ(FormatFilterConfigToml(*shipped), FormatFilterConfigToml(OperatingPoint()));
}

}  // namespace
}  // namespace doa::slam
