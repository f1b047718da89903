// How M10P packet fields map onto a doa::LaserScan: rotation sense, angle offset, valid range
// window, per-point angle interpolation and per-point sample time. The simulator uses the
// inverse mappings to write bytes that decode to the beams it ray-cast.
#pragma once

#include <cstddef>
#include <cstdint>

namespace doa::m10p {

struct M10pGeometry {
  // Rotation sense of the head seen from above. The vendor's two driver generations disagree
  // (one mirrors the angle), so it is configuration. Default true: the packet angle grows
  // clockwise, so the scan angle (counter-clockwise positive) is its negative.
  bool clockwise = true;
  // Counter-clockwise angle, in the sensor frame (x forward, y left), of the lidar's 0° mark.
  double angle_offset_deg = 0.0;
  // Valid window (the vendor launch file's filter); readings outside are kInvalidRange.
  float min_range_m = 0.15F;
  float max_range_m = 25.0F;
  // Bit 15 of each distance word is a reflectivity flag; the distance is the low 15 bits.
  bool high_reflection_mode = false;
  // Add the device-information packet's angle correction (0.01°) to angle_offset_deg.
  bool apply_device_angle_correction = false;
};

// Per-point angle interpolation: point k of a packet with m distance words lies at
// A + 15°·k/m (A = start angle). m counts ALL slots, valid or not (the older vendor driver's
// choice): a slot's position is fixed by its sample time, so the angle of a return does not
// depend on whether its neighbours returned. Result in [0, 36000) centidegrees.
double PointPacketAngleCdeg(std::uint16_t start_angle_cdeg, std::size_t k, std::size_t m);

// Packet angle (0.01°, any real value) → scan angle (radians, CCW positive, in (−π, π]):
//   clockwise:        −packet_deg + offset_deg
//   counter-clockwise: packet_deg + offset_deg
// `extra_offset_cdeg` is the device angle correction when it is applied (else 0).
double PacketAngleToScanAngleRad(const M10pGeometry& geometry, double packet_angle_cdeg,
                                 double extra_offset_cdeg = 0.0);
// The exact inverse: scan angle (radians) → packet angle in [0, 36000) centidegrees.
double ScanAngleToPacketAngleCdeg(const M10pGeometry& geometry, double scan_angle_rad,
                                  double extra_offset_cdeg = 0.0);

// Distance word → LaserScan range: 0xFFFF → kNoReturnRange; outside [min, max] →
// kInvalidRange; else metres. In high-reflection mode the low 15 bits are the distance.
float DistanceWordToRangeM(const M10pGeometry& geometry, std::uint16_t word);
// Range → distance word, for writers: non-finite (no return or invalid) → 0xFFFF; otherwise
// rounded to mm and clamped to 0..0xFFFE (0..0x7FFF in high-reflection mode, flag clear).
std::uint16_t RangeMToDistanceWord(const M10pGeometry& geometry, double range_m);

// Timing convention (what the scan assembler assumes and a simulator must produce):
//  - the receive stamp of a packet is the time its LAST byte arrived (docs/replay-format.md);
//  - the last point was sampled one transmission time earlier: length · 10 bits / 500000 baud
//    (20 µs per byte);
//  - the m points were sampled evenly, one point period apart, where a point period is
//    (revolution period / 24) / m; the revolution period is estimated from the wrap-to-wrap
//    times and starts at the nominal 1/12 s.
// So point k of m was sampled at: stamp − TransmissionTimeNs(length) − (m−1−k)·period/(24·m).
inline constexpr std::int64_t kLinkBaud = 500000;
inline constexpr std::int64_t kBitsPerByte = 10;  // 8N1: start + 8 data + stop
inline constexpr std::int64_t kNominalRevolutionPeriodNs = 83'333'333;  // 12 Hz
inline constexpr std::int64_t kPacketsPerRevolution = 24;

inline constexpr std::int64_t TransmissionTimeNs(std::size_t length_bytes) {
  return static_cast<std::int64_t>(length_bytes) * kBitsPerByte * 1'000'000'000 / kLinkBaud;
}
std::int64_t PointSampleTimeNs(std::int64_t packet_stamp_ns, std::size_t length_bytes,
                               std::size_t k, std::size_t m, std::int64_t revolution_period_ns);

}  // namespace doa::m10p
