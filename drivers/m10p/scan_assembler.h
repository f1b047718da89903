// Turns M10P data packets into doa::LaserScan revolutions: a new scan starts where the packet
// angle wraps past 0° (a packet straddling 0° is split between the two scans), each point gets
// the interpolated angle and the range conventions of common/laser_scan.h, and each scan is
// stamped with the sample times of its first and last point (timing model in m10p_geometry.h).
// Fixed memory, no allocation, no logging.
#pragma once

#include <cstdint>

#include "common/laser_scan.h"
#include "drivers/m10p/m10p_geometry.h"
#include "drivers/m10p/m10p_packet.h"

namespace doa::m10p {

struct ScanAssemblerOptions {
  M10pGeometry geometry;
  // Scans with fewer beams (the partial revolution at start-up, fragments around a silence)
  // are dropped and counted. A full revolution has about 1667.
  std::uint32_t min_beams_per_scan = 100;
  // A silence longer than this (or a stamp going backwards) ends the scan in progress: bytes
  // were lost, so the next packet does not continue it.
  std::int64_t max_packet_gap_ns = 100'000'000;
};

struct ScanAssemblerStats {
  std::uint64_t packets = 0;
  std::uint64_t scans = 0;                 // scans delivered to the sink
  std::uint64_t points = 0;                // beams in delivered scans
  std::uint64_t valid_points = 0;          // beams with a finite range in delivered scans
  std::uint64_t no_return_points = 0;      // 0xFFFF words (kNoReturnRange)
  std::uint64_t out_of_window_points = 0;  // outside [min_range_m, max_range_m] (kInvalidRange)
  std::uint64_t short_scans_dropped = 0;
  std::uint64_t gaps = 0;               // scans ended by a silence or a stamp regression
  std::uint64_t bad_angle_packets = 0;  // start angle >= 36000: packet ignored
  std::uint64_t overflowed_scans = 0;   // scans ended because LaserScan::kMaxBeams was reached
};

// Receives what the assembler (and the decoder in m10p_decoder.h) produce. The scan reference
// is valid only during the call: copy it out (e.g. into a queue slot).
class ScanSink {
 public:
  virtual ~ScanSink() = default;
  virtual void OnScan(const LaserScan& scan) = 0;
  virtual void OnDeviceInfo(const DeviceInfoPacket& info) { static_cast<void>(info); }
};

class ScanAssembler {
 public:
  explicit ScanAssembler(const ScanAssemblerOptions& options = {});

  // Adds one packet whose last byte arrived at `stamp_ns`; completed scans go to `sink`.
  void AddPacket(const DataPacket& packet, std::int64_t stamp_ns, ScanSink& sink);
  // Delivers the scan in progress (end of a stream), if long enough.
  void Flush(ScanSink& sink);
  // Drops the scan in progress (e.g. after the port was reopened), keeping the counters.
  void Reset();

  // The device-information packet's correction; used only when
  // geometry.apply_device_angle_correction is set.
  void SetDeviceAngleCorrection(std::int16_t correction_cdeg);

  const ScanAssemblerStats& stats() const { return stats_; }
  const ScanAssemblerOptions& options() const { return options_; }
  // Current estimate of the revolution period (wrap to wrap), starting at the nominal 1/12 s.
  std::int64_t revolution_period_ns() const { return revolution_period_ns_; }

 private:
  void Emit(ScanSink& sink);
  void NoteWrap(std::int64_t wrap_point_ns);

  ScanAssemblerOptions options_;
  double extra_offset_cdeg_ = 0.0;
  LaserScan scan_;
  std::uint32_t scan_valid_points_ = 0;
  bool have_previous_point_ = false;
  double previous_angle_cdeg_ = 0.0;
  bool have_previous_packet_ = false;
  std::int64_t previous_packet_stamp_ns_ = 0;
  bool have_previous_wrap_ = false;
  std::int64_t previous_wrap_ns_ = 0;
  std::int64_t revolution_period_ns_ = kNominalRevolutionPeriodNs;
  ScanAssemblerStats stats_;
};

}  // namespace doa::m10p
