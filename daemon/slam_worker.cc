#include "daemon/slam_worker.h"

#include <algorithm>
#include <thread>

#include "common/monotonic_clock.h"

namespace doa::daemon {

SlamWorker::SlamWorker(slam::ParticleFilter& filter, slam::DegeneracySource& source,
                       Channel<ReceivedScan>& scans, Channel<OdometrySample>& odometry,
                       const SlamWorkerOptions& options, SlamHealth& health)
    : filter_(filter),
      source_(source),
      scans_(scans),
      odometry_(odometry),
      options_(options),
      health_(health),
      ring_(static_cast<std::size_t>(options.sync.odometry_ring)) {}

SlamWorker::~SlamWorker() { delete snapshot_ready_.exchange(nullptr); }

void SlamWorker::Run(const std::atomic<bool>& stop, const std::atomic<bool>& lidar_ended,
                     const std::atomic<bool>& odometry_ended) {
  while (!stop.load(std::memory_order_relaxed)) {
    health_.heartbeat.Add();
    ServeSnapshot();
    if (!has_pending_) {
      // Read the flag before trying the channel: a scan pushed before `ended` is then seen.
      const bool lidar_done = lidar_ended.load(std::memory_order_acquire);
      if (scans_.try_pop(pending_)) {
        has_pending_ = true;
      } else if (lidar_done) {
        finished_.store(true, std::memory_order_release);
        return;
      }
    }
    if (!has_pending_) {
      if (!options_.lossless) PullOdometry(0);
      // Idle: nothing to do for at least a millisecond (a scan is 83 ms, a CAN sample 20 ms).
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    const bool odometry_done = odometry_ended.load(std::memory_order_acquire);
    if (TryProcessPending(odometry_done, MonotonicNowNs()) == Step::kWaiting) {
      health_.held_scans.Set(1 + static_cast<std::int64_t>(scans_.size_approx()));
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    } else {
      health_.held_scans.Set(0);
    }
  }
}

void SlamWorker::PullOdometry(std::int64_t stamp_ns) {
  OdometrySample sample;
  const auto needed = [&] {
    return !options_.lossless || ring_.empty() || ring_.Newest().stamp_ns < stamp_ns;
  };
  // A stamp not after the newest is rejected (and counted) by the ring.
  while (needed() && odometry_.try_pop(sample)) ring_.Push(sample);
}

SlamWorker::Step SlamWorker::TryProcessPending(bool odometry_ended, std::int64_t now_wall_ns) {
  const std::int64_t stamp_ns = pending_.scan.first_stamp_ns;
  PullOdometry(stamp_ns);
  const OdometryAt at = ring_.At(stamp_ns);
  switch (at.lookup) {
    case OdometryLookup::kInterpolated:
    case OdometryLookup::kExact:
      Process(at.pose);
      return Step::kProcessed;
    case OdometryLookup::kTooOld:
      // Before the odometry history: either before the first sample ever, or the scan waited
      // longer than the ring holds. Nothing to interpolate from.
      health_.dropped_too_old.Add();
      has_pending_ = false;
      return Step::kDropped;
    case OdometryLookup::kNotYet:
    case OdometryLookup::kEmpty:
      break;
  }
  // The odometry after the scan's stamp has not arrived yet.
  const bool waited_enough =
      odometry_ended || (!options_.lossless && now_wall_ns - pending_.received_wall_ns >
                                                   SecondsToNs(options_.sync.max_odometry_wait_s));
  if (!waited_enough) return Step::kWaiting;
  if (options_.sync.late_odometry == "extrapolate" && !ring_.empty() &&
      NsToSeconds(stamp_ns - ring_.Newest().stamp_ns) <= options_.sync.max_extrapolation_s) {
    health_.extrapolated.Add();
    Process(ExtrapolateOdometry(ring_.Newest(), stamp_ns));
    return Step::kProcessed;
  }
  health_.dropped_late.Add();
  has_pending_ = false;
  return Step::kDropped;
}

void SlamWorker::Process(const Pose2D& odometry_pose) {
  has_pending_ = false;
  const std::int64_t start_ns = MonotonicNowNs();
  // The two-phase form of ParticleFilter::ProcessReading, to see the update's outcome.
  const bool updated = filter_.AddReading(pending_.scan, odometry_pose);
  if (updated) {
    const double factor = source_.FactorFor(filter_.PendingUpdate());
    const slam::UpdateOutcome outcome = filter_.CompleteUpdate(factor);
    health_.updates.Add();
    if (outcome.resampled) health_.resamples.Add();
    health_.factor.Set(outcome.degeneracy_factor);
    health_.neff.Set(outcome.neff);
    const std::int64_t end_ns = MonotonicNowNs();
    const double update_ms = static_cast<double>(end_ns - start_ns) * 1e-6;
    health_.update_ms.Set(update_ms);
    if (update_ms > health_.update_ms_max.Get()) health_.update_ms_max.Set(update_ms);
    health_.last_update_wall_ns.Set(end_ns);
  }
  ++readings_;
  last_stamp_ns_ = pending_.scan.first_stamp_ns;
  latest_.Store({pending_.scan.first_stamp_ns, filter_.BestPose(), odometry_pose, readings_});
  health_.scans_processed.Add();
  health_.last_scan_wall_ns.Set(MonotonicNowNs());
  if (observer_ != nullptr) {
    observer_->OnScan({pending_.scan.first_stamp_ns, filter_.BestPose(), odometry_pose, updated,
                       health_.factor.Get(), health_.neff.Get(), health_.updates.Get(), readings_},
                      pending_.scan, filter_);
  }
}

std::uint64_t SlamWorker::RequestSnapshot() {
  return snapshot_requested_.fetch_add(1, std::memory_order_acq_rel) + 1;
}

void SlamWorker::ServeSnapshot() {
  const std::uint64_t requested = snapshot_requested_.load(std::memory_order_acquire);
  if (requested == snapshot_served_) return;
  // Rendering allocates and takes milliseconds: it happens here, between two scans, only when
  // the I/O thread asks (periodic save, save-map), never on the per-scan path.
  std::unique_ptr<MapSnapshot> snapshot = SnapshotNow();
  snapshot->request = requested;
  snapshot_served_ = requested;
  // Hand over; an older snapshot the I/O thread has not collected is replaced.
  delete snapshot_ready_.exchange(snapshot.release(), std::memory_order_acq_rel);
}

std::unique_ptr<MapSnapshot> SlamWorker::TakeSnapshot() {
  return std::unique_ptr<MapSnapshot>(snapshot_ready_.exchange(nullptr, std::memory_order_acq_rel));
}

std::unique_ptr<MapSnapshot> SlamWorker::SnapshotNow() {
  auto snapshot = std::make_unique<MapSnapshot>();
  snapshot->request = snapshot_requested_.load(std::memory_order_acquire);
  snapshot->image = slam::RenderMap(filter_.BestMap());
  snapshot->trajectory = filter_.BestTrajectory();
  if (readings_ > 0) {
    snapshot->tiles = CopyGridTiles(filter_.BestMap());
    snapshot->point = {filter_.BestPose(), last_stamp_ns_, readings_};
  }
  // As doa-offline writes it: TUM readers expect increasing time (stable for equal stamps).
  std::stable_sort(
      snapshot->trajectory.begin(), snapshot->trajectory.end(),
      [](const StampedPose& a, const StampedPose& b) { return a.stamp_s < b.stamp_s; });
  return snapshot;
}

}  // namespace doa::daemon
