// CLOCK_MONOTONIC in nanoseconds: the time base of every sample the daemon reads.
#pragma once

#include <time.h>

#include <cstdint>

namespace doa {

inline std::int64_t MonotonicNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

inline constexpr double NsToSeconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }
inline constexpr std::int64_t SecondsToNs(double s) {
  return static_cast<std::int64_t>(s * 1e9 + (s >= 0 ? 0.5 : -0.5));
}

}  // namespace doa
