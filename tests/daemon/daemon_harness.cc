#include "daemon_harness.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/monotonic_clock.h"
#include "common/source_paths.h"
#include "daemon/control_client.h"
#include "daemon/control_protocol.h"

namespace doa::daemon::testing {

DaemonConfig SmallTestConfig() {
  Result<DaemonConfig> config = ParseConfig(
      "[slam]\nparticles = 8\nlinear_update_m = 0.2\nangular_update_rad = 0.2\n"
      "[doa]\nsource = \"off\"\n"
      "[output]\nmap_save_period_s = 0.0\nstatus_period_s = 0.2\n"
      "[realtime]\nmlockall = false\n"
      "[daemon]\nlog_level = \"warn\"\nshutdown_timeout_s = 20.0\n",
      "test-config");
  EXPECT_TRUE(config.ok()) << config.error().message;
  return config.ok() ? *config : DaemonConfig{};
}

DaemonConfig DoaOnTestConfig() {
  DaemonConfig config = SmallTestConfig();
  config.filter.particles = 30;
  config.doa.source = "network";
  config.doa.weights = std::string(doa::SourceDirectory()) + "/nn/models/doa-agent.doaw";
  return config;
}

pid_t ForkDaemon(const RunOptions& options, std::initializer_list<int> close_in_child) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    for (int fd : close_in_child) ::close(fd);
    const int code = RunDaemon(options);
    // exit(), not _exit(): LeakSanitizer checks the daemon itself when the child ends.
    std::exit(code);
  }
  return pid;
}

std::optional<int> WaitForExit(pid_t pid, std::chrono::milliseconds timeout, int* signal_out) {
  const std::int64_t deadline = MonotonicNowNs() + timeout.count() * 1'000'000;
  while (true) {
    int status = 0;
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) {
      if (WIFEXITED(status)) return WEXITSTATUS(status);
      if (signal_out != nullptr && WIFSIGNALED(status)) *signal_out = WTERMSIG(status);
      return std::nullopt;
    }
    if (MonotonicNowNs() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return std::nullopt;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

bool WaitForSocket(const std::string& socket_path, std::chrono::milliseconds timeout) {
  const std::int64_t deadline = MonotonicNowNs() + timeout.count() * 1'000'000;
  while (MonotonicNowNs() < deadline) {
    if (auto client = ControlClient::Connect(socket_path); client.ok()) {
      if (client->Request("status", 1000).ok()) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

std::map<std::string, std::string, std::less<>> QueryStatus(const std::string& socket_path) {
  auto client = ControlClient::Connect(socket_path);
  if (!client.ok()) return {};
  auto reply = client->Request("status", 3000);
  if (!reply.ok()) return {};
  auto parsed = ParseReplyLine(*reply);
  if (!parsed.ok() || parsed->word != "status") return {};
  return parsed->fields;
}

std::string QueryPose(const std::string& socket_path) {
  auto client = ControlClient::Connect(socket_path);
  if (!client.ok()) return client.error().message;
  auto reply = client->Request("pose", 3000);
  return reply.ok() ? *reply : reply.error().message;
}

void SleepUntil(std::int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

std::string ReadText(const std::string& path) {
  std::ifstream file(path);
  std::stringstream buffer;
  buffer << file.rdbuf();
  return buffer.str();
}

std::string LastLine(const std::string& path) {
  std::istringstream text(ReadText(path));
  std::string line;
  std::string last;
  while (std::getline(text, line)) last = line;
  return last;
}

Trajectory ReadTrajectory(const std::string& path) {
  Result<Trajectory> trajectory = ReadTumFile(path);
  EXPECT_TRUE(trajectory.ok()) << trajectory.error().message;
  return trajectory.ok() ? *trajectory : Trajectory{};
}

}  // namespace doa::daemon::testing
