// firmware/apply-firmware on a fake SD card (boot partition + root file system in a temp
// folder): the dry run changes nothing and says what it would do; the real run writes the
// expected files; a second run changes nothing.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "common/source_paths.h"
#include "temp_dir.h"

namespace doa::daemon::testing {
namespace {

const std::string kScript = std::string(doa::SourceDirectory()) + "/firmware/apply-firmware";

struct ScriptRun {
  int exit_code = -1;
  std::string output;
};

ScriptRun RunScript(const std::string& arguments) {
  ScriptRun run;
  const std::string command = "bash " + kScript + " " + arguments + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  std::array<char, 512> chunk{};
  std::size_t n = 0;
  while ((n = std::fread(chunk.data(), 1, chunk.size(), pipe)) > 0)
    run.output.append(chunk.data(), n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

std::string ReadText(const std::string& path) {
  std::ifstream file(path);
  std::stringstream buffer;
  buffer << file.rdbuf();
  return buffer.str();
}

// Every file under `dir` with its contents (symlinks as their destination).
std::map<std::string, std::string> Snapshot(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (entry.is_symlink()) {
      files[entry.path().string()] = "-> " + std::filesystem::read_symlink(entry.path()).string();
    } else if (entry.is_regular_file()) {
      files[entry.path().string()] = ReadText(entry.path().string());
    }
  }
  return files;
}

class ApplyFirmware : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(dir_.File("bootfs"));
    std::filesystem::create_directories(dir_.File("rootfs/etc"));
    std::ofstream(dir_.File("bootfs/config.txt")) << "arm_64bit=1\n[all]\n";
    std::ofstream(dir_.File("bootfs/cmdline.txt"))
        << "console=serial0,115200 console=tty1 root=PARTUUID=1234-02 rootwait isolcpus=2\n";
  }
  std::string Arguments(const std::string& extra) const {
    return "--root " + dir_.File("rootfs") + " --boot " + dir_.File("bootfs") + " " + extra;
  }
  TempDir dir_;
};

TEST_F(ApplyFirmware, DryRunChangesNothingAndShowsTheChanges) {
  const auto before = Snapshot(dir_.path());
  const ScriptRun run = RunScript(Arguments("--dry-run --lidar uart"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(Snapshot(dir_.path()), before) << "a dry run must not touch the card";
  EXPECT_NE(run.output.find("+dtoverlay=mcp2515-can0,oscillator=16000000,interrupt=25"),
            std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("+enable_uart=1"), std::string::npos);
  EXPECT_NE(run.output.find("-console=serial0,115200 console=tty1"), std::string::npos);
  EXPECT_NE(
      run.output.find("would change: " + dir_.File("rootfs/etc/udev/rules.d/99-doa-lidar.rules")),
      std::string::npos);
  EXPECT_NE(
      run.output.find("would change: " + dir_.File("rootfs/etc/systemd/network/80-can0.network")),
      std::string::npos);
  EXPECT_NE(run.output.find("dry run, 6 change(s) not made"), std::string::npos) << run.output;
}

TEST_F(ApplyFirmware, AppliesOnceAndIsIdempotent) {
  const ScriptRun first = RunScript(Arguments("--lidar usb"));
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const std::string config = ReadText(dir_.File("bootfs/config.txt"));
  EXPECT_EQ(config.rfind("arm_64bit=1\n[all]\n# BEGIN doa-slam\n", 0), 0U) << config;
  EXPECT_NE(config.find("dtoverlay=mcp2515-can0"), std::string::npos);
  EXPECT_EQ(config.find("enable_uart"), std::string::npos) << "USB lidar: UART untouched";
  // USB lidar: the serial console stays; the old isolcpus is replaced, not duplicated.
  EXPECT_EQ(ReadText(dir_.File("bootfs/cmdline.txt")),
            "console=serial0,115200 console=tty1 root=PARTUUID=1234-02 rootwait isolcpus=3 "
            "nohz_full=3 rcu_nocbs=3 irqaffinity=0-2\n");
  EXPECT_NE(ReadText(dir_.File("rootfs/etc/udev/rules.d/99-doa-lidar.rules")).find("0403"),
            std::string::npos);
  EXPECT_NE(
      ReadText(dir_.File("rootfs/etc/systemd/network/80-can0.network")).find("BitRate=500000"),
      std::string::npos);
  EXPECT_EQ(std::filesystem::read_symlink(dir_.File(
                "rootfs/etc/systemd/system/multi-user.target.wants/systemd-networkd.service")),
            "/lib/systemd/system/systemd-networkd.service");
  EXPECT_EQ(ReadText(dir_.File("bootfs/config.txt.doa-backup")), "arm_64bit=1\n[all]\n");

  const auto after_first = Snapshot(dir_.path());
  const ScriptRun second = RunScript(Arguments("--lidar usb"));
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_NE(second.output.find("0 change(s) made"), std::string::npos) << second.output;
  EXPECT_EQ(Snapshot(dir_.path()), after_first);

  // Switching to the UART wiring replaces the block and the rule, drops the serial console.
  const ScriptRun uart = RunScript(Arguments("--lidar uart"));
  ASSERT_EQ(uart.exit_code, 0) << uart.output;
  const std::string uart_config = ReadText(dir_.File("bootfs/config.txt"));
  EXPECT_EQ(uart_config.find("# BEGIN doa-slam"), uart_config.rfind("# BEGIN doa-slam"));
  EXPECT_NE(uart_config.find("dtoverlay=disable-bt"), std::string::npos);
  EXPECT_EQ(ReadText(dir_.File("bootfs/cmdline.txt")).find("console=serial0"), std::string::npos);
}

TEST_F(ApplyFirmware, RejectsBadArgumentsAndMissingFiles) {
  EXPECT_EQ(RunScript(Arguments("--lidar bluetooth")).exit_code, 1);
  EXPECT_EQ(RunScript(Arguments("--frobnicate")).exit_code, 1);
  const ScriptRun missing =
      RunScript("--root " + dir_.File("rootfs") + " --boot " + dir_.File("nowhere"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("config.txt not found"), std::string::npos) << missing.output;
}

}  // namespace
}  // namespace doa::daemon::testing
