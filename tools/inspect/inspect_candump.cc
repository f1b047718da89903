#include <cinttypes>
#include <cstdio>

#include "drivers/can_odom/agilex_protocol.h"
#include "drivers/can_odom/candump_log.h"
#include "tools/inspect/inspect.h"

namespace doa::inspect {

std::string FormatCandumpSummary(const CandumpSummary& s) {
  char line[256];
  std::snprintf(line, sizeof line,
                "frames=%" PRIu64 " odom_frames=%" PRIu64 " unknown=%" PRIu64
                " final_x_m=%.6f final_y_m=%.6f final_yaw_rad=%.6f",
                s.frames, s.odom_frames, s.unknown, s.final_x_m, s.final_y_m, s.final_yaw_rad);
  return line;
}

Result<CandumpSummary> InspectCandump(const std::string& path, const CandumpInspectOptions& options,
                                      std::ostream& out) {
  Result<can_odom::CandumpFileReader> reader =
      can_odom::CandumpFileReader::Open(path, {.skip_bad_lines = options.skip_bad_lines});
  if (!reader.ok()) return reader.error();
  can_odom::AgilexV2Protocol protocol;
  can_odom::WheelOdometryIntegrator integrator(options.odometry);
  CandumpSummary summary;
  while (true) {
    Result<std::optional<can_odom::CanFrame>> next = reader->Next();
    if (!next.ok()) return next.error();
    if (!next->has_value()) break;
    const can_odom::CanFrame& frame = **next;
    ++summary.frames;
    const can_odom::OdometryEvent event = protocol.Decode(frame);
    const bool moved = integrator.AddEvent(event);
    if (!options.per_frame_lines) continue;
    char line[200];
    const double t_s = static_cast<double>(frame.stamp_ns) * 1e-9;
    switch (event.kind) {
      case can_odom::OdometryEvent::Kind::kWheelOdometers: {
        const Pose2D& pose = integrator.latest().pose;
        std::snprintf(line, sizeof line,
                      "%.6f 0x%03X odometers left_mm=%d right_mm=%d%s x_m=%.4f y_m=%.4f "
                      "yaw_rad=%.4f\n",
                      t_s, frame.id, event.left_mm, event.right_mm, moved ? "" : " (rejected)",
                      pose.x_m, pose.y_m, pose.yaw_rad);
        break;
      }
      case can_odom::OdometryEvent::Kind::kBodyVelocity:
        std::snprintf(line, sizeof line,
                      "%.6f 0x%03X velocity linear_mps=%.3f angular_radps=%.3f\n", t_s, frame.id,
                      event.linear_velocity_mps, event.angular_velocity_radps);
        break;
      case can_odom::OdometryEvent::Kind::kIgnored:
        std::snprintf(line, sizeof line, "%.6f 0x%03X %s\n", t_s, frame.id,
                      frame.id == can_odom::agilex::kSystemStateId ? "system state" : "motor");
        break;
      case can_odom::OdometryEvent::Kind::kUnknownId:
        std::snprintf(line, sizeof line, "%.6f 0x%03X unknown id\n", t_s, frame.id);
        break;
      case can_odom::OdometryEvent::Kind::kMalformed:
        std::snprintf(line, sizeof line, "%.6f 0x%03X malformed (dlc %u)\n", t_s, frame.id,
                      static_cast<unsigned>(frame.dlc));
        break;
    }
    out << line;
  }
  summary.odom_frames = protocol.stats().odometry_frames;
  summary.unknown = protocol.stats().unknown_frames;
  summary.final_x_m = integrator.latest().pose.x_m;
  summary.final_y_m = integrator.latest().pose.y_m;
  summary.final_yaw_rad = integrator.latest().pose.yaw_rad;
  return summary;
}

}  // namespace doa::inspect
