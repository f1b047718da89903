#include "drivers/m10p/m10p_geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/laser_scan.h"
#include "common/pose2d.h"
#include "drivers/m10p/m10p_packet.h"

namespace doa::m10p {
namespace {

constexpr double kRadPerCdeg = std::numbers::pi / 18000.0;

double WrapCdeg(double cdeg) {
  double wrapped = std::fmod(cdeg, 36000.0);
  if (wrapped < 0.0) wrapped += 36000.0;
  // fmod of a value just below a multiple of 36000 can round up to exactly 36000.
  if (wrapped >= 36000.0) wrapped -= 36000.0;
  return wrapped;
}

}  // namespace

double PointPacketAngleCdeg(std::uint16_t start_angle_cdeg, std::size_t k, std::size_t m) {
  if (m == 0) return WrapCdeg(start_angle_cdeg);
  return WrapCdeg(static_cast<double>(start_angle_cdeg) + static_cast<double>(kPacketSpanCdeg) *
                                                              static_cast<double>(k) /
                                                              static_cast<double>(m));
}

double PacketAngleToScanAngleRad(const M10pGeometry& geometry, double packet_angle_cdeg,
                                 double extra_offset_cdeg) {
  const double sense = geometry.clockwise ? -1.0 : 1.0;
  const double cdeg =
      sense * packet_angle_cdeg + geometry.angle_offset_deg * 100.0 + extra_offset_cdeg;
  return NormalizeAngleRad(cdeg * kRadPerCdeg);
}

double ScanAngleToPacketAngleCdeg(const M10pGeometry& geometry, double scan_angle_rad,
                                  double extra_offset_cdeg) {
  const double sense = geometry.clockwise ? -1.0 : 1.0;
  const double cdeg = sense * (scan_angle_rad / kRadPerCdeg - geometry.angle_offset_deg * 100.0 -
                               extra_offset_cdeg);
  return WrapCdeg(cdeg);
}

float DistanceWordToRangeM(const M10pGeometry& geometry, std::uint16_t word) {
  if (word == kNoReturnWord) return kNoReturnRange;
  const std::uint16_t mm =
      geometry.high_reflection_mode ? static_cast<std::uint16_t>(word & 0x7FFF) : word;
  const float range_m = static_cast<float>(mm) * 0.001F;
  if (range_m < geometry.min_range_m || range_m > geometry.max_range_m) return kInvalidRange;
  return range_m;
}

std::uint16_t RangeMToDistanceWord(const M10pGeometry& geometry, double range_m) {
  if (!std::isfinite(range_m)) return kNoReturnWord;
  const double max_mm = geometry.high_reflection_mode ? 0x7FFF : 0xFFFE;
  const double mm = std::clamp(std::round(range_m * 1000.0), 0.0, max_mm);
  return static_cast<std::uint16_t>(mm);
}

std::int64_t PointSampleTimeNs(std::int64_t packet_stamp_ns, std::size_t length_bytes,
                               std::size_t k, std::size_t m, std::int64_t revolution_period_ns) {
  const std::int64_t last_point_ns = packet_stamp_ns - TransmissionTimeNs(length_bytes);
  if (m == 0 || k + 1 >= m) return last_point_ns;
  const std::int64_t points_before_last = static_cast<std::int64_t>(m - 1 - k);
  // period/(24·m) per point, computed in one division so rounding does not accumulate.
  return last_point_ns - points_before_last * revolution_period_ns /
                             (kPacketsPerRevolution * static_cast<std::int64_t>(m));
}

}  // namespace doa::m10p
