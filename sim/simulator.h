// The simulator's in-process stream: per lidar revolution the decoded LaserScan, the wheel
// odometry at its stamp, the ground truth at its stamp and the degeneracy label — for the PPO
// trainer, the filter's tests and the replay writer. The scan is the simulated M10P's bytes run
// through the real parser and scan assembler (drivers/m10p), the odometry is the simulated
// AgileX 0x311 frames run through the real integrator (drivers/can_odom), so a replay folder
// written from the same traffic decodes to exactly these frames (sim/replay_reader.h).
// Deterministic: the same scenario and seed give the same frames and the same bytes.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include "common/laser_scan.h"
#include "common/odometry_sample.h"
#include "common/pose2d.h"
#include "common/result.h"
#include "drivers/can_odom/can_frame.h"
#include "sim/scenario.h"

namespace doa::sim {

inline constexpr double kGroundTruthRateHz = 100.0;

struct SimFrame {
  std::uint64_t index = 0;  // scans delivered before this one
  LaserScan scan;
  std::int64_t stamp_ns = 0;  // scan.first_stamp_ns: the filter's reading stamp
  Pose2D odometry_pose;       // odometry frame (starts at the origin), at stamp_ns
  Pose2D true_pose;           // world frame, base pose at stamp_ns
  bool degenerate = false;    // ground-truth label of this revolution (sim/degeneracy_label.h)
  double eigen_ratio = 0.0;
  int label_returns = 0;
};

// Observer of the raw traffic, called in stamp order (the replay writer).
class TrafficSink {
 public:
  virtual ~TrafficSink() = default;
  // One M10P packet; stamp_ns = arrival of its last byte.
  virtual void OnLidarPacket(std::span<const std::uint8_t> bytes, std::int64_t stamp_ns) = 0;
  // One CAN frame, stamped on arrival (whole microseconds, the candump resolution).
  virtual void OnCanFrame(const can_odom::CanFrame& frame) = 0;
  virtual void OnGroundTruth(std::int64_t stamp_ns, const Pose2D& pose) = 0;
  // Each new integrated odometry sample (after its 0x311 frame).
  virtual void OnOdometry(const OdometrySample& sample) { static_cast<void>(sample); }
};

struct SimStats {
  std::uint64_t lidar_packets = 0;
  std::uint64_t lidar_bytes = 0;
  std::uint64_t can_frames = 0;
  std::uint64_t ground_truth_samples = 0;
  std::uint64_t scans = 0;
  std::uint64_t dropped_scans = 0;  // decoded but without odometry around them
};

class Simulator {
 public:
  // `seed` overrides the scenario's seed.
  static Result<std::unique_ptr<Simulator>> Create(const Scenario& scenario,
                                                   std::optional<std::uint64_t> seed = {});
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // The next revolution; false once the route (and its final dwell) is over.
  bool Next(SimFrame& frame);
  // Optional observer of every packet, frame and ground-truth sample (nullptr: none).
  void SetTrafficSink(TrafficSink* sink);

  // Ground truth of the base at any stamp on the simulator's clock.
  Pose2D TruePoseAt(std::int64_t stamp_ns) const;
  std::int64_t time_origin_ns() const;
  // Simulated time span: route duration plus a short tail so the last scans get odometry.
  double duration_s() const;
  std::uint64_t seed() const;
  const Scenario& scenario() const;
  const SimStats& stats() const;
  // The integrator options a reader of this run's CAN traffic must use.
  double odometry_track_width_m() const;

 private:
  struct Impl;
  explicit Simulator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace doa::sim
