// libFuzzer target: arbitrary bytes as a resume.state (what a restarted daemon loads its map
// from). Errors are values; what decodes has a finite pose and a grid of known cells.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "daemon/resume_state.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const auto state = doa::daemon::DecodeResumeState(bytes, "resume.state");
  if (!state.ok()) return 0;
  const doa::Pose2D& p = state->point.map_pose;
  if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.yaw_rad)) std::abort();
  int a = 0, b = 0, c = 0, d = 0;
  static_cast<void>(state->grid->KnownBounds(a, b, c, d));
  return 0;
}
