#include "daemon/liveview/live_view.h"

#include <fmt/format.h>

#include <algorithm>

#include "common/embedded_file.h"
#include "common/monotonic_clock.h"
#include "daemon/liveview/grid_message.h"
#include "mcap/foxglove_json.h"
#include "mcap/robot_log.h"
#include "slam/particle_filter.h"

namespace doa::daemon {

std::span<const EmbeddedFile> LiveViewWebFiles();  // generated (CMakeLists.txt)

namespace {

constexpr std::size_t kMaxQueuedScanPoses = 64;
constexpr int kTickMs = 20;

std::string_view ContentType(std::string_view name) {
  if (name.ends_with(".html")) return "text/html; charset=utf-8";
  if (name.ends_with(".js")) return "text/javascript; charset=utf-8";
  if (name.ends_with(".css")) return "text/css; charset=utf-8";
  return "application/octet-stream";
}

}  // namespace

LiveView::LiveView(const LiveViewOptions& options) : options_(options) {
  const auto add = [&](Channel id, std::string_view topic, std::string_view schema) {
    liveview::ChannelInfo info;
    info.id = id;
    info.topic = std::string(topic);
    info.schema_name = std::string(schema);
    info.schema = std::string(mcap::SchemaText(schema));
    channels_.push_back(std::move(info));
  };
  add(kMap, "/map", "foxglove.Grid");
  add(kPose, mcap::kPoseTopic, "foxglove.PoseInFrame");
  add(kTf, mcap::kTfTopic, "foxglove.FrameTransform");
  add(kScan, "/scan", "foxglove.LaserScan");
  add(kParticles, "/particles", "foxglove.PosesInFrame");
  add(kFactor, mcap::kFactorTopic, "doa.DegeneracyFactor");
  add(kStatus, mcap::kStatusTopic, "foxglove.Log");
}

LiveView::~LiveView() { Stop(); }

Result<std::unique_ptr<LiveView>> LiveView::Start(const LiveViewOptions& options) {
  std::unique_ptr<LiveView> view(new LiveView(options));
  liveview::TransportOptions transport;
  transport.bind_address = options.config.bind_address;
  transport.port = static_cast<std::uint16_t>(options.config.port);
  transport.max_clients = static_cast<std::size_t>(options.config.max_clients);
  transport.max_queued_bytes = static_cast<std::size_t>(options.config.client_queue_kb) * 1024;
  transport.max_message_bytes = static_cast<std::size_t>(options.config.max_request_kb) * 1024;
  transport.tick_ms = kTickMs;
  transport.serve_http = options.config.status_page;
  transport.on_thread_start = options.on_thread_start;
  std::string error;
  view->transport_ = liveview::WsTransport::Listen(transport, *view, error);
  if (!view->transport_) return Error{"[liveview] " + error};
  view->transport_->Run();  // after transport_ is set: the handlers use it
  return view;
}

void LiveView::Stop() {
  if (stopped_.exchange(true)) return;
  if (transport_) transport_->Stop();
}

std::uint16_t LiveView::port() const { return transport_ ? transport_->port() : 0; }

// --- SLAM thread --------------------------------------------------------------------------------

void LiveView::OnScan(const ScanOutcome& outcome, const LaserScan& scan,
                      const slam::ParticleFilter& filter) {
  staging_.outcome = outcome;
  staging_.scan = scan;
  const std::size_t count = std::min(filter.ParticleCount(), LiveFrame::kMaxParticles);
  for (std::size_t i = 0; i < count; ++i) staging_.particles[i] = filter.ParticlePose(i);
  staging_.particle_count = static_cast<std::uint32_t>(count);
  frame_.Store(staging_);
}

// --- I/O thread ---------------------------------------------------------------------------------

void LiveView::OnScanPose(std::int64_t stamp_ns, const Pose2D& pose) {
  {
    const std::lock_guard<std::mutex> lock(inbox_mutex_);
    if (inbox_.scan_poses.size() >= kMaxQueuedScanPoses) inbox_.scan_poses.pop_front();
    inbox_.scan_poses.emplace_back(stamp_ns, pose);
    inbox_.newest_stamp_ns = std::max(inbox_.newest_stamp_ns, stamp_ns);
  }
  if (transport_) transport_->Wake();
}

void LiveView::OnOdometryPose(std::int64_t stamp_ns, const Pose2D& pose) {
  const std::lock_guard<std::mutex> lock(inbox_mutex_);
  inbox_.odometry_pose.emplace(stamp_ns, pose);
  inbox_.newest_stamp_ns = std::max(inbox_.newest_stamp_ns, stamp_ns);
}

void LiveView::OnStatus(const std::string& line, bool degraded) {
  const std::lock_guard<std::mutex> lock(inbox_mutex_);
  inbox_.status.emplace(line, degraded);
}

bool LiveView::WantsMap(std::int64_t now_ns) {
  if (map_subscribers_.load(std::memory_order_relaxed) == 0) return false;
  if (last_map_request_ns_ != 0 &&
      now_ns - last_map_request_ns_ < SecondsToNs(options_.config.map_period_s)) {
    return false;
  }
  last_map_request_ns_ = now_ns;
  return true;
}

void LiveView::OnMap(std::shared_ptr<const slam::MapImage> image) {
  {
    const std::lock_guard<std::mutex> lock(inbox_mutex_);
    inbox_.map = std::move(image);
  }
  if (transport_) transport_->Wake();
}

std::string LiveView::StatusFields() const {
  const liveview::TransportStats stats =
      transport_ ? transport_->stats() : liveview::TransportStats{};
  return fmt::format(
      " liveview=on liveview_port={} liveview_clients={} liveview_sent={} liveview_drops={} "
      "liveview_bad_requests={} liveview_protocol_errors={} liveview_rejected={} "
      "liveview_maps={} liveview_map_downsample={}",
      port(), stats.open, sent_.load(), drops_.load(), bad_requests_.load(), stats.protocol_errors,
      stats.rejected, maps_sent_.load(), map_downsample_.load());
}

// --- the live view's thread ---------------------------------------------------------------------

void LiveView::OnOpen(liveview::ConnectionId id) {
  std::vector<std::uint32_t> ids;
  for (const liveview::ChannelInfo& channel : channels_) ids.push_back(channel.id);
  clients_.emplace(id, Client(std::move(ids)));
  (void)transport_->SendText(id, liveview::ServerInfoJson("doa-slamd", options_.session_id));
  (void)transport_->SendText(id, liveview::AdvertiseJson(channels_));
}

void LiveView::OnClose(liveview::ConnectionId id) {
  const auto it = clients_.find(id);
  if (it == clients_.end()) return;
  clients_.erase(it);
  CountMapSubscribers();
}

void LiveView::Reply(liveview::ConnectionId id, const liveview::ClientSession::Reply& reply) {
  for (const std::string& status : reply.status_json) (void)transport_->SendText(id, status);
}

void LiveView::OnText(liveview::ConnectionId id, const std::string& text) {
  const auto it = clients_.find(id);
  if (it == clients_.end()) return;
  const std::uint64_t before = it->second.session.bad_requests();
  const liveview::ClientSession::Reply reply = it->second.session.HandleText(text);
  bad_requests_.fetch_add(it->second.session.bad_requests() - before, std::memory_order_relaxed);
  Reply(id, reply);
  for (std::uint32_t channel : reply.subscribed) {
    if (channel == kMap && !latched_map_.empty()) {
      SendTo(id, it->second, kMap, latched_map_stamp_ns_, latched_map_);
    }
    if (channel == kStatus && !latched_status_.empty()) {
      SendTo(id, it->second, kStatus, latched_status_stamp_ns_, latched_status_);
    }
  }
  CountMapSubscribers();
}

void LiveView::OnBinary(liveview::ConnectionId id, const std::string& bytes) {
  const auto it = clients_.find(id);
  if (it == clients_.end()) return;
  const liveview::ClientSession::Reply reply = it->second.session.HandleBinary(bytes);
  bad_requests_.fetch_add(1, std::memory_order_relaxed);
  Reply(id, reply);
}

liveview::HttpReply LiveView::OnHttp(const std::string& path) {
  const std::string name = path == "/" ? "index.html" : path.substr(path.find_last_of('/') + 1);
  liveview::HttpReply reply;
  const EmbeddedFile* file =
      path.find("..") == std::string::npos ? FindEmbeddedFile(LiveViewWebFiles(), name) : nullptr;
  if (file == nullptr) return reply;  // 404
  reply.status = 200;
  reply.content_type = std::string(ContentType(file->name));
  reply.body = std::string(file->data);
  return reply;
}

void LiveView::CountMapSubscribers() {
  int count = 0;
  for (const auto& [id, client] : clients_) count += client.session.SubscriptionFor(kMap) ? 1 : 0;
  map_subscribers_.store(count, std::memory_order_relaxed);
}

void LiveView::SendTo(liveview::ConnectionId id, Client& client, std::uint32_t channel,
                      std::int64_t stamp_ns, const std::string& payload) {
  const std::optional<std::uint32_t> subscription = client.session.SubscriptionFor(channel);
  if (!subscription) return;
  const std::string frame = liveview::MessageDataFrame(
      *subscription, static_cast<std::uint64_t>(std::max<std::int64_t>(stamp_ns, 0)), payload);
  switch (transport_->SendBinary(id, frame)) {
    case liveview::SendResult::kSent:
      sent_.fetch_add(1, std::memory_order_relaxed);
      break;
    case liveview::SendResult::kDropped:
      drops_.fetch_add(1, std::memory_order_relaxed);
      break;
    case liveview::SendResult::kGone:
      break;
  }
}

void LiveView::Publish(std::uint32_t channel, std::int64_t stamp_ns, const std::string& payload) {
  for (auto& [id, client] : clients_) SendTo(id, client, channel, stamp_ns, payload);
}

void LiveView::OnTick() {
  Inbox inbox;
  {
    const std::lock_guard<std::mutex> lock(inbox_mutex_);
    inbox.scan_poses.swap(inbox_.scan_poses);
    inbox.odometry_pose.swap(inbox_.odometry_pose);
    inbox.status.swap(inbox_.status);
    inbox.map.swap(inbox_.map);
    inbox.newest_stamp_ns = inbox_.newest_stamp_ns;
  }
  newest_stamp_ns_ = std::max(newest_stamp_ns_, inbox.newest_stamp_ns);
  if (clients_.empty()) {
    if (inbox.map) latched_map_.clear();  // rebuilt when someone subscribes
    return;
  }
  for (const auto& [stamp_ns, pose] : inbox.scan_poses) {
    Publish(kPose, stamp_ns, mcap::PoseInFrameJson(stamp_ns, mcap::kMapFrame, pose));
    Publish(kTf, stamp_ns,
            mcap::FrameTransformJson(stamp_ns, mcap::kMapFrame, mcap::kBaseFrame, pose));
  }
  const std::int64_t now_ns = MonotonicNowNs();
  if (inbox.odometry_pose &&
      now_ns - last_odometry_sent_ns_ >= SecondsToNs(1.0 / options_.config.pose_rate_hz)) {
    last_odometry_sent_ns_ = now_ns;
    const auto& [stamp_ns, pose] = *inbox.odometry_pose;
    Publish(kTf, stamp_ns,
            mcap::FrameTransformJson(stamp_ns, mcap::kMapFrame, mcap::kBaseFrame, pose));
  }
  if (frame_.Generation() != frame_generation_) {
    // The 23 kB frame is copied only when there is something new.
    auto frame = std::make_unique<LiveFrame>();
    std::uint64_t generation = 0;
    if (frame_.TryLoad(*frame, &generation) && generation != frame_generation_) {
      frame_generation_ = generation;
      const ScanOutcome& outcome = frame->outcome;
      Publish(kFactor, outcome.stamp_ns,
              mcap::DegeneracyFactorJson(outcome.stamp_ns, outcome.factor, outcome.neff,
                                         outcome.updated, outcome.updates));
      if (now_ns - last_scan_sent_ns_ >= SecondsToNs(1.0 / options_.config.scan_rate_hz)) {
        last_scan_sent_ns_ = now_ns;
        const Pose2D sensor = Compose(outcome.map_pose, options_.laser_mount);
        Publish(kScan, outcome.stamp_ns,
                mcap::LaserScanJson(outcome.stamp_ns, mcap::kMapFrame, sensor, frame->scan));
        Publish(kParticles, outcome.stamp_ns,
                mcap::PosesInFrameJson(outcome.stamp_ns, mcap::kMapFrame,
                                       std::span(frame->particles).first(frame->particle_count)));
      }
    }
  }
  if (inbox.status) {
    const auto& [line, degraded] = *inbox.status;
    latched_status_stamp_ns_ = newest_stamp_ns_;
    latched_status_ =
        mcap::LogJson(newest_stamp_ns_, degraded ? mcap::LogLevel::kWarning : mcap::LogLevel::kInfo,
                      line, "doa-slamd");
    Publish(kStatus, latched_status_stamp_ns_, latched_status_);
  }
  if (inbox.map) {
    const liveview::GridMessage grid =
        liveview::GridJson(newest_stamp_ns_, *inbox.map, options_.config.max_map_cells);
    map_downsample_.store(grid.downsample, std::memory_order_relaxed);
    latched_map_ = grid.json;
    latched_map_stamp_ns_ = newest_stamp_ns_;
    maps_sent_.fetch_add(1, std::memory_order_relaxed);
    Publish(kMap, latched_map_stamp_ns_, latched_map_);
  }
}

}  // namespace doa::daemon
