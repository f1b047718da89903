// Restores the sample times of revolutions that were read out of a backlog.
//
// The receive path stamps bytes when a read returns them. When the reader or the transport
// stalls (a starved thread, a USB hiccup, an emulator's host falling behind), the bytes wait in
// a buffer and then arrive together: every revolution of the backlog gets nearly the same,
// late stamp. The SLAM thread then takes the odometry at that stamp for all of them, so during
// a turn a dozen scans that were sampled over a second are matched from one pose — measured on
// the HIL office replay, a 1 s backlog at the start of a turn leaves the filter 0.6-1 rad off.
//
// What is known regardless of the transport: the M10P samples 20 000 points per second
// (m10p-serial.md, "Rate"), so consecutive revolutions were sampled at least the sweep time of
// the earlier one apart: n beams took n · 50 µs. A receive stamp is an upper bound of the true
// time. So, going backwards from the newest revolution, each held revolution's stamps are
// lowered to at most (next revolution's first stamp − its own sweep time · sweep_slack). Stamps
// only ever move earlier and never past their receipt; on a steady stream (revolutions a
// period apart) nothing changes.
//
// To see a backlog it must hold revolutions: one arriving on pace (from its predecessor's
// spacing less pace_jitter_ns to one and a half periods after it) releases everything held,
// itself included, so a steady stream passes straight through with no added latency. One
// arriving after a silence is held until the next shows whether a backlog follows (at most one
// period); one arriving sooner is part of a backlog and held with it — also when the backlog
// drains only 1.4-3× faster than the lidar samples (the emulated board's USB path did: 26-53 ms
// apart), which a looser "half a sweep" rule mistook for pace, releasing revolutions up to 0.9 s
// late. A quiet
// read (no bytes for the read timeout: nothing is queued) or the end of the stream releases
// all; a full hold releases the oldest. Fixed memory after construction, no logging.
#pragma once

#include <cstdint>
#include <vector>

#include "common/laser_scan.h"
#include "drivers/m10p/scan_assembler.h"

namespace doa::m10p {

struct BacklogRestamperOptions {
  // The most revolutions held while a backlog drains: 32 = 2.7 s of M10P data (512 kB). The
  // emulated board showed a 1.6 s backlog of 20 revolutions under host load; a real FTDI
  // adapter overflows earlier (loses bytes instead).
  std::size_t max_held_scans = 32;
  // The M10P's sample period (20 000 points/s).
  std::int64_t point_period_ns = 50'000;
  // Fraction of a revolution's sweep time kept between consecutive first stamps: below 1 so a
  // device sampling up to 5 % faster than nominal is never pushed into the past.
  double sweep_slack = 0.95;
  // Gaps longer than this (a silence, not a steady stream) hold the revolution for one more.
  std::int64_t max_pace_gap_ns = kNominalRevolutionPeriodNs * 3 / 2;
  // How much sooner than its predecessor's spacing a revolution may arrive and still be on
  // pace: receive jitter (an FTDI adapter's 16 ms latency timer, scheduling).
  std::int64_t pace_jitter_ns = 20'000'000;
};

struct BacklogRestamperStats {
  std::uint64_t scans = 0;            // revolutions passed downstream
  std::uint64_t restamped_scans = 0;  // of those, moved earlier by more than 1 ms
  std::int64_t max_shift_ns = 0;      // largest move earlier
  std::uint64_t forced_releases = 0;  // released early because the hold was full
};

class BacklogRestamper final : public ScanSink {
 public:
  // `downstream` receives the revolutions in order, with corrected stamps.
  BacklogRestamper(ScanSink& downstream, const BacklogRestamperOptions& options = {});

  // From the assembler (m10p_decoder.h): a completed revolution stamped on receipt.
  void OnScan(const LaserScan& scan) override;
  void OnDeviceInfo(const DeviceInfoPacket& info) override { downstream_.OnDeviceInfo(info); }

  // Nothing is queued behind the held revolutions (a read timed out) or the stream ended:
  // releases everything held.
  void ReleaseAll();
  // After a reconnect: releases what is held and forgets the previous revolution's stamp.
  void Reset();

  std::size_t held() const { return held_count_; }
  const BacklogRestamperStats& stats() const { return stats_; }

 private:
  struct Held {
    LaserScan scan;             // as received
    std::int64_t first_ns = 0;  // corrected first stamp (≤ scan.first_stamp_ns)
  };
  Held& Slot(std::size_t i) { return held_[(head_ + i) % held_.size()]; }
  // sweep_slack · beams · point period: > 0, the assembler never emits an empty revolution.
  std::int64_t MinSpacingNs(const LaserScan& earlier) const;
  void PropagateBackwards();
  void ReleaseOldest();

  ScanSink& downstream_;
  BacklogRestamperOptions options_;
  std::vector<Held> held_;  // ring, sized once
  std::size_t head_ = 0;
  std::size_t held_count_ = 0;
  bool have_previous_ = false;
  std::int64_t previous_received_first_ns_ = 0;
  std::int64_t previous_spacing_ns_ = 0;
  bool have_released_ = false;
  std::int64_t last_released_first_ns_ = 0;
  std::int64_t last_released_spacing_ns_ = 0;
  BacklogRestamperStats stats_;
};

}  // namespace doa::m10p
