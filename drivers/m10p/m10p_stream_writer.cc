#include "drivers/m10p/m10p_stream_writer.h"

#include <algorithm>

namespace doa::m10p {
namespace {

std::size_t PointsInPacket(std::uint32_t points_per_revolution, std::uint64_t packet_in_rev) {
  const std::uint64_t p = points_per_revolution;
  const std::uint64_t n = static_cast<std::uint64_t>(kPacketsPerRevolution);
  return static_cast<std::size_t>((packet_in_rev + 1) * p / n - packet_in_rev * p / n);
}

}  // namespace

M10pStreamWriter::M10pStreamWriter(const StreamWriterOptions& options) : options_(options) {
  const auto max_points = static_cast<std::uint32_t>(kPacketsPerRevolution * kMaxPointsPerPacket);
  options_.points_per_revolution =
      std::clamp<std::uint32_t>(options_.points_per_revolution,
                                static_cast<std::uint32_t>(kPacketsPerRevolution), max_points);
  options_.first_packet_index %= static_cast<std::uint32_t>(kPacketsPerRevolution);
  options_.start_angle_offset_cdeg =
      static_cast<std::uint16_t>(options_.start_angle_offset_cdeg % kPacketSpanCdeg);
  PlanNext();
}

void M10pStreamWriter::PlanNext() {
  const auto packets_per_rev = static_cast<std::uint64_t>(kPacketsPerRevolution);
  const std::uint64_t absolute = packet_index_ + options_.first_packet_index;
  const std::uint64_t in_rev = absolute % packets_per_rev;
  const std::size_t m = PointsInPacket(options_.points_per_revolution, in_rev);
  plan_.point_count = m;
  plan_.start_angle_cdeg = static_cast<std::uint16_t>(
      (in_rev * kPacketSpanCdeg + options_.start_angle_offset_cdeg) % kFullCircleCdeg);
  const std::int64_t period = options_.revolution_period_ns;
  // Packet j covers [start + j·T/24, start + (j+1)·T/24); its points are T/(24·m) apart.
  const std::int64_t first_point_ns =
      options_.start_ns + static_cast<std::int64_t>(packet_index_) * period / kPacketsPerRevolution;
  const std::int64_t spacing_total = static_cast<std::int64_t>(m - 1) * period /
                                     (kPacketsPerRevolution * static_cast<std::int64_t>(m));
  const std::int64_t last_point_ns = first_point_ns + spacing_total;
  const std::size_t length = kDataPacketOverheadBytes + 2 * m;
  plan_.stamp_ns = last_point_ns + TransmissionTimeNs(length);
  for (std::size_t k = 0; k < m; ++k) {
    // The decoder's formula, so decoded sample times match to the nanosecond.
    plan_.sample_ns[k] = PointSampleTimeNs(plan_.stamp_ns, length, k, m, period);
    plan_.scan_angle_rad[k] = PacketAngleToScanAngleRad(
        options_.geometry, PointPacketAngleCdeg(plan_.start_angle_cdeg, k, m));
  }
}

PacketRecord M10pStreamWriter::AppendPacket(std::span<const double> ranges_m,
                                            std::vector<std::uint8_t>& out) {
  std::array<std::uint16_t, kMaxPointsPerPacket> words{};
  for (std::size_t k = 0; k < plan_.point_count; ++k) {
    words[k] =
        k < ranges_m.size() ? RangeMToDistanceWord(options_.geometry, ranges_m[k]) : kNoReturnWord;
  }
  return AppendPacketWords(std::span<const std::uint16_t>(words.data(), plan_.point_count), out);
}

PacketRecord M10pStreamWriter::AppendPacketWords(std::span<const std::uint16_t> words,
                                                 std::vector<std::uint8_t>& out) {
  std::array<std::uint16_t, kMaxPointsPerPacket> padded{};
  std::fill(padded.begin(), padded.end(), kNoReturnWord);
  std::copy_n(words.begin(), std::min(words.size(), plan_.point_count), padded.begin());
  std::array<std::uint8_t, kMaxDataPacketBytes> packet{};
  const std::size_t length = EncodeDataPacket(
      plan_.start_angle_cdeg, options_.motor_speed,
      std::span<const std::uint16_t>(padded.data(), plan_.point_count), {}, packet);
  const PacketRecord record{bytes_written_, plan_.stamp_ns};
  out.insert(out.end(), packet.begin(), packet.begin() + static_cast<std::ptrdiff_t>(length));
  bytes_written_ += length;
  ++packets_written_;
  ++packet_index_;
  PlanNext();
  return record;
}

}  // namespace doa::m10p
