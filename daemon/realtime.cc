#include "daemon/realtime.h"

#include <fmt/format.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace doa::daemon {

Status ApplyThreadSettings(std::string_view thread_name, const ThreadSettings& settings) {
  // The kernel keeps 15 characters of a thread name.
  const std::string name(thread_name.substr(0, 15));
  pthread_setname_np(pthread_self(), name.c_str());

  sched_param param{};
  const int policy = settings.policy == "fifo" ? SCHED_FIFO : SCHED_OTHER;
  param.sched_priority = policy == SCHED_FIFO ? static_cast<int>(settings.priority) : 0;
  if (const int error = pthread_setschedparam(pthread_self(), policy, &param); error != 0) {
    return Error{fmt::format("thread {}: cannot set {} priority {}: {} (LimitRTPRIO?)", name,
                             settings.policy, settings.priority, std::strerror(error))};
  }
  if (settings.cpu >= 0) {
    if (settings.cpu >= CPU_SETSIZE) {
      return Error{fmt::format("thread {}: cpu {} is out of range", name, settings.cpu)};
    }
    cpu_set_t cpus;
    CPU_ZERO(&cpus);
    CPU_SET(static_cast<std::size_t>(settings.cpu), &cpus);
    if (const int error = pthread_setaffinity_np(pthread_self(), sizeof cpus, &cpus); error != 0) {
      return Error{fmt::format("thread {}: cannot pin to cpu {}: {}", name, settings.cpu,
                               std::strerror(error))};
    }
  }
  return Status::Ok();
}

Status LockMemory() {
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    return Error{fmt::format("mlockall: {} (LimitMEMLOCK?)", std::strerror(errno))};
  }
  return Status::Ok();
}

}  // namespace doa::daemon
