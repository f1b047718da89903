// BacklogRestamper: a steady stream passes unchanged and without delay; revolutions read out
// of a backlog get stamps back that are within the slack of their sample times; a real silence
// of the device is not mistaken for a backlog; order, count and bounds always hold.
#include "drivers/m10p/backlog_restamper.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace doa::m10p {
namespace {

constexpr std::int64_t kPeriodNs = 83'350'000;  // 1667 beams at 20 kHz
constexpr std::uint32_t kFullBeams = 1667;

struct Recorded {
  std::int64_t first_ns;
  std::int64_t last_ns;
  std::uint32_t beams;
};

class RecordingSink : public ScanSink {
 public:
  void OnScan(const LaserScan& scan) override {
    out.push_back({scan.first_stamp_ns, scan.last_stamp_ns, scan.beam_count});
  }
  std::vector<Recorded> out;
};

// A revolution of `beams` beams whose first point arrived at `first_ns` (receipt stamp).
LaserScan MakeScan(std::int64_t first_ns, std::uint32_t beams = kFullBeams) {
  LaserScan scan;
  for (std::uint32_t i = 0; i < beams; ++i) static_cast<void>(scan.PushBeam(0.0F, 1.0F));
  scan.first_stamp_ns = first_ns;
  scan.last_stamp_ns = first_ns + static_cast<std::int64_t>(beams - 1) * 50'000;
  return scan;
}

TEST(BacklogRestamperTest, SteadyStreamPassesUnchangedWithoutDelay) {
  RecordingSink sink;
  BacklogRestamper restamper(sink);
  std::mt19937 prng(42);
  std::uniform_int_distribution<std::int64_t> jitter_ns(0, 16'000'000);  // FTDI latency timer
  std::vector<std::int64_t> sent;
  for (int k = 0; k < 200; ++k) {
    const std::int64_t stamp = 1'000'000'000 + k * kPeriodNs + jitter_ns(prng);
    sent.push_back(stamp);
    restamper.OnScan(MakeScan(stamp));
    // Only the very first revolution waits (no predecessor to judge its pace by).
    if (k > 0) {
      EXPECT_EQ(restamper.held(), 0U) << "revolution " << k;
    }
  }
  ASSERT_EQ(sink.out.size(), sent.size());
  for (std::size_t k = 0; k < sent.size(); ++k) EXPECT_EQ(sink.out[k].first_ns, sent[k]);
  EXPECT_EQ(restamper.stats().restamped_scans, 0U);
}

// Backlogs of 1 s, 1.6 s (seen on the emulated board under host load) and 2.5 s: the
// revolutions sampled during the stall arrive together when it ends.
TEST(BacklogRestamperTest, BacklogGetsItsSampleTimesBack) {
  for (const int backlog : {12, 19, 30}) {
    RecordingSink sink;
    BacklogRestamper restamper(sink);
    const std::int64_t t0 = 5'000'000'000;
    std::vector<std::int64_t> truth;
    int k = 0;
    for (; k < 20; ++k) {  // steady
      truth.push_back(t0 + k * kPeriodNs);
      restamper.OnScan(MakeScan(truth.back()));
    }
    const std::int64_t stall_end = truth.back() + backlog * kPeriodNs;
    for (int b = 0; b < backlog; ++b, ++k) {
      truth.push_back(t0 + k * kPeriodNs);
      restamper.OnScan(MakeScan(stall_end + b * 200'000));
      EXPECT_GE(restamper.held(), 1U) << "a backlog is held until it has drained";
    }
    for (int s = 0; s < 10; ++s, ++k) {  // the live stream again, on pace
      truth.push_back(t0 + k * kPeriodNs);
      restamper.OnScan(
          MakeScan(std::max(truth.back(), stall_end + backlog * 200'000 + (s + 1) * kPeriodNs)));
    }
    restamper.ReleaseAll();
    ASSERT_EQ(sink.out.size(), truth.size());
    // Received up to `backlog` periods late; restored to within the 5 % slack per
    // revolution of the backlog and never earlier than sampled.
    const std::int64_t bound_ns = backlog * kPeriodNs / 20 + 5'000'000;
    for (std::size_t i = 20; i < 20U + static_cast<std::size_t>(backlog); ++i) {
      const std::int64_t late_ns = sink.out[i].first_ns - truth[i];
      EXPECT_GE(late_ns, -1'000'000) << "backlog " << backlog << " revolution " << i;
      EXPECT_LE(late_ns, bound_ns) << "backlog " << backlog << " revolution " << i;
      EXPECT_EQ(sink.out[i].last_ns - sink.out[i].first_ns,
                static_cast<std::int64_t>(kFullBeams - 1) * 50'000)
          << "the whole revolution moves";
    }
    for (std::size_t i = 1; i < sink.out.size(); ++i) {
      EXPECT_GT(sink.out[i].first_ns, sink.out[i - 1].first_ns) << "revolution " << i;
    }
    EXPECT_GE(restamper.stats().restamped_scans, static_cast<std::uint64_t>(backlog - 1));
    EXPECT_EQ(restamper.stats().forced_releases, 0U);
    // The first of the backlog was received (backlog − 1) periods late and is moved back by
    // all of that but the slack.
    EXPECT_GT(restamper.stats().max_shift_ns, (backlog - 1) * kPeriodNs - bound_ns);
  }
}

// A backlog that drains slowly: after a 1 s stall the revolutions come 26-53 ms apart (what
// the emulated board's USB path delivered), not all at once.
TEST(BacklogRestamperTest, SlowlyDrainingBacklogIsStillABacklog) {
  RecordingSink sink;
  BacklogRestamper restamper(sink);
  const std::int64_t t0 = 5'000'000'000;
  std::vector<std::int64_t> truth;
  int k = 0;
  for (; k < 20; ++k) {
    truth.push_back(t0 + k * kPeriodNs);
    restamper.OnScan(MakeScan(truth.back()));
  }
  std::int64_t receipt = truth.back() + 1'000'000'000;
  std::mt19937 prng(42);
  std::uniform_int_distribution<std::int64_t> drain_gap_ns(26'000'000, 53'000'000);
  while (true) {
    truth.push_back(t0 + k * kPeriodNs);
    ++k;
    if (receipt <= truth.back()) break;  // caught up: this one arrives live
    restamper.OnScan(MakeScan(receipt));
    receipt += drain_gap_ns(prng);
  }
  truth.pop_back();
  --k;
  for (int s = 0; s < 5; ++s, ++k) {
    truth.push_back(t0 + k * kPeriodNs);
    restamper.OnScan(MakeScan(truth.back() + 2'000'000));
  }
  restamper.ReleaseAll();
  ASSERT_EQ(sink.out.size(), truth.size());
  const std::int64_t backlog = static_cast<std::int64_t>(truth.size()) - 25;
  const std::int64_t bound_ns = backlog * kPeriodNs / 20 + 5'000'000;
  for (std::size_t i = 20; i < truth.size(); ++i) {
    const std::int64_t late_ns = sink.out[i].first_ns - truth[i];
    EXPECT_GE(late_ns, -1'000'000) << "revolution " << i;
    EXPECT_LE(late_ns, bound_ns) << "revolution " << i << " of a " << backlog
                                 << "-revolution backlog";
  }
}

TEST(BacklogRestamperTest, DeviceSilenceIsNotABacklog) {
  RecordingSink sink;
  BacklogRestamper restamper(sink);
  std::vector<std::int64_t> sent;
  for (int k = 0; k < 10; ++k) sent.push_back(k * kPeriodNs);
  // The lidar really stopped for a second (unplugged, restarted): then a steady stream again.
  for (int k = 0; k < 10; ++k) sent.push_back(2'000'000'000 + k * kPeriodNs);
  for (std::size_t i = 0; i < sent.size(); ++i) {
    restamper.OnScan(MakeScan(sent[i]));
    if (i == 10) {
      EXPECT_EQ(restamper.held(), 1U) << "held one period to see what follows";
    }
  }
  restamper.ReleaseAll();
  ASSERT_EQ(sink.out.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) EXPECT_EQ(sink.out[i].first_ns, sent[i]);
  EXPECT_EQ(restamper.stats().restamped_scans, 0U);
}

TEST(BacklogRestamperTest, FragmentSpacingFollowsItsBeamCount) {
  RecordingSink sink;
  BacklogRestamper restamper(sink);
  restamper.OnScan(MakeScan(0));
  restamper.OnScan(MakeScan(kPeriodNs));
  // A revolution cut at a stall: its second part (500 beams, the rest of the turn) and the
  // next full revolution arrive together.
  const std::int64_t late = 3'000'000'000;
  restamper.OnScan(MakeScan(late, 500));
  restamper.OnScan(MakeScan(late + 100'000));
  restamper.ReleaseAll();
  ASSERT_EQ(sink.out.size(), 4U);
  // The fragment took 500 · 50 µs = 25 ms to sample: it is moved back by 0.95 of that, not by
  // a whole revolution.
  EXPECT_EQ(sink.out[3].first_ns - sink.out[2].first_ns,
            static_cast<std::int64_t>(0.95 * 500 * 50'000));
  EXPECT_EQ(sink.out[3].first_ns, late + 100'000);
}

TEST(BacklogRestamperTest, OverlongBacklogReleasesOldestAndStaysOrdered) {
  RecordingSink sink;
  BacklogRestamperOptions options;
  options.max_held_scans = 4;
  BacklogRestamper restamper(sink, options);
  restamper.OnScan(MakeScan(0));
  restamper.OnScan(MakeScan(kPeriodNs));
  for (int b = 0; b < 10; ++b) restamper.OnScan(MakeScan(2'000'000'000 + b * 1000));
  EXPECT_EQ(restamper.held(), 4U);
  restamper.ReleaseAll();
  ASSERT_EQ(sink.out.size(), 12U);
  // 10 in the backlog, 4 fit: the 5th to the 10th each push the oldest out.
  EXPECT_EQ(restamper.stats().forced_releases, 6U);
  for (std::size_t i = 1; i < sink.out.size(); ++i) {
    EXPECT_GT(sink.out[i].first_ns, sink.out[i - 1].first_ns) << "revolution " << i;
  }
}

// Random receipt stamps (bursts, silences, equal stamps, fragments): every revolution comes out
// once, in order, never later than received, strictly increasing.
TEST(BacklogRestamperTest, RandomArrivalsKeepInvariants) {
  std::mt19937 prng(42);
  for (int trial = 0; trial < 50; ++trial) {
    RecordingSink sink;
    BacklogRestamperOptions options;
    options.max_held_scans = 1 + prng() % 20;
    BacklogRestamper restamper(sink, options);
    std::vector<std::int64_t> sent;
    std::int64_t t = 0;
    for (int k = 0; k < 300; ++k) {
      const auto kind = static_cast<std::uint32_t>(prng() % 10);
      t += kind < 5   ? kPeriodNs
           : kind < 8 ? static_cast<std::int64_t>(prng() % 1000) * 1000
                      : static_cast<std::int64_t>(prng() % 2000) * 1'000'000;
      sent.push_back(t);
      restamper.OnScan(
          MakeScan(t, kind == 9 ? static_cast<std::uint32_t>(100 + prng() % 1500) : kFullBeams));
      if (prng() % 50 == 0) restamper.ReleaseAll();
    }
    restamper.ReleaseAll();
    ASSERT_EQ(sink.out.size(), sent.size()) << "trial " << trial;
    for (std::size_t i = 0; i < sent.size(); ++i) {
      EXPECT_LE(sink.out[i].first_ns, sent[i]) << "trial " << trial << " revolution " << i;
      if (i > 0 && sent[i] > sent[i - 1]) {
        EXPECT_GT(sink.out[i].first_ns, sink.out[i - 1].first_ns)
            << "trial " << trial << " revolution " << i;
      }
    }
  }
}

}  // namespace
}  // namespace doa::m10p
