// Writes a byte-exact M10P stream (what the lidar would put on the wire) for simulators, test
// fixtures, samples and benchmarks, following the timing model of m10p_geometry.h exactly, so
// the real decoder reproduces the planned beam angles and sample times.
//
//   M10pStreamWriter writer(options);
//   for (...) {
//     const PacketPlan& plan = writer.plan();           // angles + sample times of the points
//     ranges[k] = RayCast(plan.scan_angle_rad[k], plan.sample_ns[k]);
//     PacketRecord rec = writer.AppendPacket(ranges, bytes);  // rec → one m10p.index line
//   }
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "drivers/m10p/m10p_geometry.h"
#include "drivers/m10p/m10p_packet.h"

namespace doa::m10p {

// One m10p.index line: the packet's first byte in the stream and the time its last byte
// arrived (docs/replay-format.md).
struct PacketRecord {
  std::uint64_t offset_bytes = 0;
  std::int64_t stamp_ns = 0;
  friend bool operator==(const PacketRecord&, const PacketRecord&) = default;
};

struct PacketPlan {
  std::uint16_t start_angle_cdeg = 0;
  std::size_t point_count = 0;
  std::int64_t stamp_ns = 0;                                  // arrival of the packet's last byte
  std::array<double, kMaxPointsPerPacket> scan_angle_rad{};   // LaserScan angle of each point
  std::array<std::int64_t, kMaxPointsPerPacket> sample_ns{};  // sample time of each point
};

struct StreamWriterOptions {
  M10pGeometry geometry;
  std::int64_t start_ns = 0;  // sample time of the first point of the first packet
  std::int64_t revolution_period_ns = kNominalRevolutionPeriodNs;
  // Split over 24 packets of 15°: packet j gets floor((j+1)·P/24) − floor(j·P/24) points.
  std::uint32_t points_per_revolution = 1667;
  // Packet index (0..23) within the revolution of the first packet: 0 starts at the 0° wrap.
  std::uint32_t first_packet_index = 0;
  // Added to every start angle (0..1499): a non-zero value makes one packet per revolution
  // straddle 0°, as a real lidar's packets do.
  std::uint16_t start_angle_offset_cdeg = 0;
  std::uint16_t motor_speed = 3475;
};

class M10pStreamWriter {
 public:
  explicit M10pStreamWriter(const StreamWriterOptions& options);

  // The packet AppendPacket() will write next.
  const PacketPlan& plan() const { return plan_; }

  // Encodes the planned packet with `ranges_m` (one per planned point; non-finite → 0xFFFF,
  // else rounded to mm), appends its bytes to `out` and advances to the next packet. Fewer
  // ranges than planned points are padded with no-return words.
  PacketRecord AppendPacket(std::span<const double> ranges_m, std::vector<std::uint8_t>& out);
  // Same with raw distance words (for tests that need exact words, e.g. high-reflection flags).
  PacketRecord AppendPacketWords(std::span<const std::uint16_t> words,
                                 std::vector<std::uint8_t>& out);

  std::uint64_t packets_written() const { return packets_written_; }
  std::uint64_t bytes_written() const { return bytes_written_; }

 private:
  void PlanNext();

  StreamWriterOptions options_;
  PacketPlan plan_;
  std::uint64_t packet_index_ = 0;  // counted from the first packet written
  std::uint64_t packets_written_ = 0;
  std::uint64_t bytes_written_ = 0;
};

}  // namespace doa::m10p
