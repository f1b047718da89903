#include "drivers/m10p/backlog_restamper.h"

#include <algorithm>
#include <cmath>

namespace doa::m10p {
namespace {

// A move earlier smaller than this is receive jitter, not a backlog: not counted.
constexpr std::int64_t kCountedShiftNs = 1'000'000;

}  // namespace

BacklogRestamper::BacklogRestamper(ScanSink& downstream, const BacklogRestamperOptions& options)
    : downstream_(downstream),
      options_(options),
      held_(std::max<std::size_t>(1, options.max_held_scans)) {}

std::int64_t BacklogRestamper::MinSpacingNs(const LaserScan& earlier) const {
  const double sweep_ns =
      static_cast<double>(earlier.beam_count) * static_cast<double>(options_.point_period_ns);
  return static_cast<std::int64_t>(std::floor(options_.sweep_slack * sweep_ns));
}

void BacklogRestamper::OnScan(const LaserScan& scan) {
  const std::int64_t received_first_ns = scan.first_stamp_ns;
  // On pace: the gap since the previous revolution is what a steady stream shows, so nothing
  // is queued behind this one and it can go straight through.
  bool on_pace = false;
  if (have_previous_) {
    const std::int64_t gap_ns = received_first_ns - previous_received_first_ns_;
    on_pace = gap_ns >= previous_spacing_ns_ - options_.pace_jitter_ns &&
              gap_ns <= options_.max_pace_gap_ns;
  }
  have_previous_ = true;
  previous_received_first_ns_ = received_first_ns;
  previous_spacing_ns_ = MinSpacingNs(scan);

  if (held_count_ == held_.size()) {
    ++stats_.forced_releases;
    ReleaseOldest();
  }
  Held& slot = Slot(held_count_);
  slot.scan = scan;
  slot.first_ns = received_first_ns;
  ++held_count_;
  PropagateBackwards();
  if (on_pace) ReleaseAll();
}

void BacklogRestamper::PropagateBackwards() {
  // Backwards: each revolution sampled at least its sweep before the next one's first point.
  for (std::size_t i = held_count_ - 1; i-- > 0;) {
    Held& earlier = Slot(i);
    const std::int64_t bound_ns = Slot(i + 1).first_ns - MinSpacingNs(earlier.scan);
    if (bound_ns >= earlier.first_ns) break;  // already consistent: so is everything before it
    earlier.first_ns = bound_ns;
  }
  // Forwards: at least a sweep after the revolution before (one already released, when a
  // backlog outgrew the hold or the device runs faster than nominal), and never after receipt
  // — unless the receipt stamps themselves went backwards, where order wins.
  bool have_lower = have_released_;
  std::int64_t previous_ns = last_released_first_ns_;
  std::int64_t lower_ns = last_released_first_ns_ + last_released_spacing_ns_;
  for (std::size_t i = 0; i < held_count_; ++i) {
    Held& h = Slot(i);
    if (have_lower && h.first_ns < lower_ns) {
      h.first_ns = std::max(std::min(lower_ns, h.scan.first_stamp_ns), previous_ns);
    }
    have_lower = true;
    previous_ns = h.first_ns;
    lower_ns = h.first_ns + MinSpacingNs(h.scan);
  }
}

void BacklogRestamper::ReleaseOldest() {
  Held& h = Slot(0);
  const std::int64_t shift_ns = h.scan.first_stamp_ns - h.first_ns;
  h.scan.first_stamp_ns -= shift_ns;
  h.scan.last_stamp_ns -= shift_ns;
  if (shift_ns > kCountedShiftNs) ++stats_.restamped_scans;
  stats_.max_shift_ns = std::max(stats_.max_shift_ns, shift_ns);
  ++stats_.scans;
  have_released_ = true;
  last_released_first_ns_ = h.scan.first_stamp_ns;
  last_released_spacing_ns_ = MinSpacingNs(h.scan);
  head_ = (head_ + 1) % held_.size();
  --held_count_;
  downstream_.OnScan(h.scan);
}

void BacklogRestamper::ReleaseAll() {
  while (held_count_ > 0) ReleaseOldest();
}

void BacklogRestamper::Reset() {
  ReleaseAll();
  have_previous_ = false;
}

}  // namespace doa::m10p
