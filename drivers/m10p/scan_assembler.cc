#include "drivers/m10p/scan_assembler.h"

#include <cmath>

namespace doa::m10p {
namespace {

// A wrap is a decrease of more than half a turn between consecutive points. The protocol note
// says "> 350°"; half a turn also catches a wrap when packets around 0° were lost, and a
// healthy stream never goes backwards by more than a fraction of a packet.
constexpr double kWrapDecreaseCdeg = 18000.0;

}  // namespace

ScanAssembler::ScanAssembler(const ScanAssemblerOptions& options) : options_(options) {
  scan_.min_range_m = options_.geometry.min_range_m;
  scan_.max_range_m = options_.geometry.max_range_m;
}

void ScanAssembler::SetDeviceAngleCorrection(std::int16_t correction_cdeg) {
  extra_offset_cdeg_ =
      options_.geometry.apply_device_angle_correction ? static_cast<double>(correction_cdeg) : 0.0;
}

void ScanAssembler::Reset() {
  scan_.Clear();
  scan_valid_points_ = 0;
  have_previous_point_ = false;
  have_previous_packet_ = false;
  have_previous_wrap_ = false;
}

void ScanAssembler::AddPacket(const DataPacket& packet, std::int64_t stamp_ns, ScanSink& sink) {
  ++stats_.packets;
  if (packet.start_angle_cdeg >= kFullCircleCdeg || packet.point_count == 0) {
    ++stats_.bad_angle_packets;
    return;
  }
  if (have_previous_packet_) {
    const std::int64_t gap_ns = stamp_ns - previous_packet_stamp_ns_;
    if (gap_ns < 0 || gap_ns > options_.max_packet_gap_ns) {
      ++stats_.gaps;
      Emit(sink);
      have_previous_point_ = false;
      have_previous_wrap_ = false;
    }
  }
  have_previous_packet_ = true;
  previous_packet_stamp_ns_ = stamp_ns;

  const M10pGeometry& geometry = options_.geometry;
  const std::size_t m = packet.point_count;
  for (std::size_t k = 0; k < m; ++k) {
    const double angle_cdeg = PointPacketAngleCdeg(packet.start_angle_cdeg, k, m);
    const std::int64_t point_ns =
        PointSampleTimeNs(stamp_ns, packet.length_bytes, k, m, revolution_period_ns_);
    if (have_previous_point_ && angle_cdeg + kWrapDecreaseCdeg < previous_angle_cdeg_) {
      Emit(sink);
      NoteWrap(point_ns);
    }
    have_previous_point_ = true;
    previous_angle_cdeg_ = angle_cdeg;

    const std::uint16_t word = packet.distance_words[k];
    const float range_m = DistanceWordToRangeM(geometry, word);
    if (word == kNoReturnWord) {
      ++stats_.no_return_points;
    } else if (std::isnan(range_m)) {
      ++stats_.out_of_window_points;
    } else {
      ++scan_valid_points_;
    }
    const auto angle_rad =
        static_cast<float>(PacketAngleToScanAngleRad(geometry, angle_cdeg, extra_offset_cdeg_));
    if (scan_.beam_count == 0) scan_.first_stamp_ns = point_ns;
    scan_.last_stamp_ns = point_ns;
    static_cast<void>(scan_.PushBeam(angle_rad, range_m));
    if (scan_.beam_count == LaserScan::kMaxBeams) {
      // Never wrapped within kMaxBeams points: the angle field is stuck or corrupt.
      ++stats_.overflowed_scans;
      Emit(sink);
    }
  }
}

void ScanAssembler::Flush(ScanSink& sink) {
  Emit(sink);
  have_previous_point_ = false;
  have_previous_packet_ = false;
  have_previous_wrap_ = false;
}

void ScanAssembler::Emit(ScanSink& sink) {
  if (scan_.beam_count == 0) return;
  if (scan_.beam_count >= options_.min_beams_per_scan) {
    ++stats_.scans;
    stats_.points += scan_.beam_count;
    stats_.valid_points += scan_valid_points_;
    sink.OnScan(scan_);
  } else {
    ++stats_.short_scans_dropped;
  }
  scan_.Clear();
  scan_valid_points_ = 0;
}

void ScanAssembler::NoteWrap(std::int64_t wrap_point_ns) {
  if (have_previous_wrap_) {
    const std::int64_t period_ns = wrap_point_ns - previous_wrap_ns_;
    // Only plausible periods (half to twice nominal) update the estimate; an exponential
    // average with gain 1/8 smooths the jitter of receive stamps.
    if (period_ns > kNominalRevolutionPeriodNs / 2 && period_ns < 2 * kNominalRevolutionPeriodNs) {
      revolution_period_ns_ += (period_ns - revolution_period_ns_) / 8;
    }
  }
  have_previous_wrap_ = true;
  previous_wrap_ns_ = wrap_point_ns;
}

}  // namespace doa::m10p
