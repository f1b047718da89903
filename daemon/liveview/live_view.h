// The [liveview] server: Foxglove Studio (or any Foxglove WebSocket client) connects to the
// robot and sees the map, the pose, the scan, the particle cloud, the factor a and the health
// line live; a browser gets the status page from the same port. See
// docs/daemon/live-view.md for the channels.
//
// It reads what the control socket reads and never makes the SLAM thread wait: the SLAM thread
// only stores each scan's result, scan and particle poses into a seqlock (OnScan); the I/O
// thread hands over its pose messages, status lines and rendered map snapshots through a
// mutex-protected inbox (bounded); everything else — JSON, base64, sending — happens on the
// live view's own thread (ws_transport.h), where each client's queue is bounded and a slow
// client loses messages (counted), not memory.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "common/pose2d.h"
#include "common/result.h"
#include "daemon/liveview/foxglove_protocol.h"
#include "daemon/liveview/liveview_config.h"
#include "daemon/liveview/ws_transport.h"
#include "daemon/seqlock.h"
#include "daemon/slam_observer.h"
#include "slam/map_export.h"

namespace doa::daemon {

struct LiveViewOptions {
  LiveViewConfig config;
  Pose2D laser_mount;  // the lidar in the base frame (for the scan's pose)
  std::string session_id;
  std::function<void()> on_thread_start;  // first thing on the live view's thread
};

// What the SLAM thread leaves for the live view after each scan.
struct LiveFrame {
  static constexpr std::size_t kMaxParticles = 256;
  ScanOutcome outcome;
  std::uint32_t particle_count = 0;
  std::array<Pose2D, kMaxParticles> particles{};
  LaserScan scan;
};

class LiveView final : public SlamObserver, private liveview::TransportHandler {
 public:
  static Result<std::unique_ptr<LiveView>> Start(const LiveViewOptions& options);
  ~LiveView() override;
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;
  void Stop();
  std::uint16_t port() const;

  // SLAM thread.
  void OnScan(const ScanOutcome& outcome, const LaserScan& scan,
              const slam::ParticleFilter& filter) override;
  // I/O thread.
  void OnScanPose(std::int64_t stamp_ns, const Pose2D& pose);
  void OnOdometryPose(std::int64_t stamp_ns, const Pose2D& pose);
  void OnStatus(const std::string& line, bool degraded);
  // Whether the I/O thread should ask the SLAM thread for a map snapshot now: someone watches
  // /map and the last one is map_period_s old.
  bool WantsMap(std::int64_t now_ns);
  void OnMap(std::shared_ptr<const slam::MapImage> image);
  // " liveview=on liveview_port=8765 liveview_clients=N liveview_sent=N liveview_drops=N ..."
  std::string StatusFields() const;

 private:
  explicit LiveView(const LiveViewOptions& options);
  enum Channel : std::uint32_t {
    kMap = 1,
    kPose = 2,
    kTf = 3,
    kScan = 4,
    kParticles = 5,
    kFactor = 6,
    kStatus = 7,
  };
  struct Client {
    explicit Client(std::vector<std::uint32_t> channels) : session(std::move(channels)) {}
    liveview::ClientSession session;
  };

  // TransportHandler (the live view's thread).
  void OnOpen(liveview::ConnectionId id) override;
  void OnClose(liveview::ConnectionId id) override;
  void OnText(liveview::ConnectionId id, const std::string& text) override;
  void OnBinary(liveview::ConnectionId id, const std::string& bytes) override;
  liveview::HttpReply OnHttp(const std::string& path) override;
  void OnTick() override;

  void Reply(liveview::ConnectionId id, const liveview::ClientSession::Reply& reply);
  void Publish(std::uint32_t channel, std::int64_t stamp_ns, const std::string& payload);
  void SendTo(liveview::ConnectionId id, Client& client, std::uint32_t channel,
              std::int64_t stamp_ns, const std::string& payload);
  void CountMapSubscribers();

  LiveViewOptions options_;
  std::vector<liveview::ChannelInfo> channels_;
  std::unique_ptr<liveview::WsTransport> transport_;
  // SLAM thread -> live view.
  Seqlock<LiveFrame> frame_;
  LiveFrame staging_;  // the SLAM thread's copy before Store (23 kB: not on its stack)
  // I/O thread -> live view.
  struct Inbox {
    std::deque<std::pair<std::int64_t, Pose2D>> scan_poses;  // bounded
    std::optional<std::pair<std::int64_t, Pose2D>> odometry_pose;
    std::optional<std::pair<std::string, bool>> status;
    std::shared_ptr<const slam::MapImage> map;
    std::int64_t newest_stamp_ns = 0;
  };
  std::mutex inbox_mutex_;
  Inbox inbox_;
  std::int64_t last_map_request_ns_ = 0;  // I/O thread
  std::atomic<int> map_subscribers_{0};
  // The live view's thread.
  std::map<liveview::ConnectionId, Client> clients_;
  std::uint64_t frame_generation_ = 0;
  std::int64_t last_scan_sent_ns_ = 0;
  std::int64_t last_odometry_sent_ns_ = 0;
  std::int64_t newest_stamp_ns_ = 0;
  std::string latched_map_;  // the last /map and /status payloads, for new subscribers
  std::int64_t latched_map_stamp_ns_ = 0;
  std::string latched_status_;
  std::int64_t latched_status_stamp_ns_ = 0;
  std::uint64_t closed_bad_requests_ = 0;
  // Counters any thread reads.
  std::atomic<std::uint64_t> sent_{0};
  std::atomic<std::uint64_t> drops_{0};
  std::atomic<std::uint64_t> bad_requests_{0};
  std::atomic<std::uint64_t> maps_sent_{0};
  std::atomic<int> map_downsample_{1};
  std::atomic<bool> stopped_{false};
};

}  // namespace doa::daemon
