#include "daemon/record/recorder.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/statvfs.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <vector>

#include "common/monotonic_clock.h"
#include "daemon/control_protocol.h"
#include "daemon/record/recording_sources.h"
#include "mcap/foxglove_json.h"
#include "mcap/mcap_writer.h"
#include "mcap/robot_log.h"

namespace doa::daemon {
namespace {

constexpr std::int64_t kDiskCheckPeriodNs = 2'000'000'000;
constexpr std::int64_t kRetryPeriodNs = 5'000'000'000;
constexpr std::size_t kMaxQueuedStatuses = 64;

std::span<const std::uint8_t> Bytes(const std::string& text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

std::uint64_t Unsigned(std::int64_t stamp_ns) {
  return static_cast<std::uint64_t>(std::max<std::int64_t>(stamp_ns, 0));
}

}  // namespace

// The recording thread's side: the open file, rotation, the disk bound. Only Run() touches it
// (Close() joins the thread first).
class Recorder::Writer {
 public:
  explicit Writer(const RecorderOptions& options) : options_(options) {}

  Status Open(std::int64_t now_ns) {
    std::error_code error;
    std::filesystem::create_directories(options_.directory, error);
    if (error)
      return Error{"[record] cannot create " + options_.directory + ": " + error.message()};
    const std::time_t wall = std::time(nullptr);
    std::tm local{};
    ::localtime_r(&wall, &local);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &local);
    const std::string path = fmt::format("{}/{}-{}-{:03}.mcap", options_.directory,
                                         options_.config.file_prefix, stamp, ++sequence_);
    mcap::WriterOptions writer_options;
    writer_options.profile = std::string(mcap::kProfile);
    writer_options.library = "doa-slamd";
    writer_options.chunk_bytes = static_cast<std::size_t>(options_.config.chunk_kb) * 1024;
    writer_options.compression =
        options_.config.compression == "none" ? mcap::Compression::kNone : mcap::Compression::kZstd;
    auto writer = mcap::McapWriter::Create(path, writer_options);
    if (!writer.ok()) return Error{"[record] " + writer.error().message};
    mcap::RobotChannelOptions channel_options;
    channel_options.can_interface = options_.can_interface;
    channel_options.outputs = options_.config.outputs;
    auto channels = mcap::AddRobotChannels(**writer, channel_options);
    if (!channels.ok()) return Error{"[record] " + channels.error().message};
    mcap::StringMap meta = options_.replay_meta;
    meta["recorded_by"] = "doa-slamd";
    if (Status s = (*writer)->AddMetadata(std::string(mcap::kReplayMetaName), meta); !s) {
      return Error{"[record] " + s.error().message};
    }
    writer_ = std::move(*writer);
    channels_ = *channels;
    opened_ns_ = now_ns;
    last_chunk_ns_ = now_ns;
    ++files_;
    spdlog::info("recording to {}", path);
    {
      const std::lock_guard<std::mutex> lock(file_mutex_);
      file_ = path;
    }
    EnforceDiskBound();
    return Status::Ok();
  }

  Status CloseFile() {
    if (!writer_) return Status::Ok();
    Status status = writer_->Close();
    closed_bytes_ += writer_->stats().file_bytes;
    writer_.reset();
    const std::lock_guard<std::mutex> lock(file_mutex_);
    file_.clear();
    return status;
  }

  // Whether a message may be written now (a file is open and the disk has room).
  bool Ready(std::int64_t now_ns) {
    if (now_ns - last_disk_check_ns_ >= kDiskCheckPeriodNs || last_disk_check_ns_ == 0) {
      last_disk_check_ns_ = now_ns;
      CheckFreeSpace();
    }
    if (paused_) return false;
    if (!writer_) {
      if (now_ns - last_attempt_ns_ < kRetryPeriodNs && last_attempt_ns_ != 0) return false;
      last_attempt_ns_ = now_ns;
      if (Status s = Open(now_ns); !s) {
        Failed(s);
        return false;
      }
    }
    return true;
  }

  void Write(std::uint16_t mcap::RobotChannels::*channel, std::int64_t stamp_ns,
             std::span<const std::uint8_t> data) {
    if (!writer_) return;
    const std::uint64_t stamp = Unsigned(stamp_ns);
    if (Status s = writer_->Write(channels_.*channel, stamp, stamp, data); !s) {
      Failed(s);
      return;
    }
    if (writer_->stats().file_bytes + writer_->open_chunk_bytes() >=
        static_cast<std::uint64_t>(options_.config.max_file_mb) << 20) {
      Rotate(MonotonicNowNs());
    }
  }

  void Rotate(std::int64_t now_ns) {
    if (Status s = CloseFile(); !s) Failed(s);
    if (Status s = Open(now_ns); !s) Failed(s);
  }

  // Time-driven work: the chunk period, rotation.
  void Tick(std::int64_t now_ns) {
    if (!writer_) return;
    if (now_ns - last_chunk_ns_ >= SecondsToNs(options_.config.chunk_period_s)) {
      last_chunk_ns_ = now_ns;
      if (Status s = writer_->FlushChunk(); !s) {
        Failed(s);
        return;
      }
    }
    if (now_ns - opened_ns_ >= SecondsToNs(options_.config.max_file_s)) Rotate(now_ns);
  }

  void Failed(const Status& status) {
    ++errors_;
    spdlog::error("{} (recording stops; retrying in {} s)", status.error().message,
                  kRetryPeriodNs / 1'000'000'000);
    if (writer_) {
      (void)writer_->Close();
      writer_.reset();
    }
    const std::lock_guard<std::mutex> lock(file_mutex_);
    file_.clear();
  }

  std::string file() const {
    const std::lock_guard<std::mutex> lock(file_mutex_);
    return file_;
  }
  std::uint64_t total_bytes() const {
    return closed_bytes_ + (writer_ ? writer_->stats().file_bytes : 0);
  }

  std::atomic<std::uint64_t> files_{0};
  std::atomic<std::uint64_t> errors_{0};
  std::atomic<std::uint64_t> deleted_{0};
  std::atomic<std::uint64_t> paused_drops_{0};
  std::atomic<bool> paused_{false};
  std::atomic<std::uint64_t> bytes_{0};  // published copy of total_bytes()

 private:
  void CheckFreeSpace() {
    struct statvfs info {};
    if (::statvfs(options_.directory.c_str(), &info) != 0) return;
    const std::uint64_t free_bytes = static_cast<std::uint64_t>(info.f_bavail) * info.f_frsize;
    const bool low = free_bytes < static_cast<std::uint64_t>(options_.config.min_free_mb) << 20;
    if (low != paused_.load()) {
      if (low) {
        spdlog::warn("recording paused: {} MB free in {}, [record] min_free_mb = {}",
                     free_bytes >> 20, options_.directory, options_.config.min_free_mb);
        (void)CloseFile();
      } else {
        spdlog::info("recording resumes: {} MB free", free_bytes >> 20);
      }
      paused_ = low;
    }
  }

  // Deletes this prefix's oldest recordings (never the open one) while they exceed the bound.
  void EnforceDiskBound() {
    std::error_code error;
    struct Entry {
      std::filesystem::path path;
      std::uint64_t bytes;
    };
    std::vector<Entry> entries;
    std::uint64_t total = 0;
    const std::string prefix = options_.config.file_prefix + "-";
    for (const auto& entry : std::filesystem::directory_iterator(options_.directory, error)) {
      const std::string name = entry.path().filename().string();
      if (!name.starts_with(prefix) || !name.ends_with(".mcap")) continue;
      const std::uint64_t bytes = entry.file_size(error);
      if (error) continue;
      entries.push_back({entry.path(), bytes});
      total += bytes;
    }
    // Names sort by time (YYYYmmdd-HHMMSS-sequence).
    std::sort(entries.begin(), entries.end(),
              [](const Entry& a, const Entry& b) { return a.path < b.path; });
    const std::uint64_t bound = static_cast<std::uint64_t>(options_.config.max_total_mb) << 20;
    const std::string open = file();
    for (const Entry& entry : entries) {
      if (total <= bound) break;
      if (entry.path.string() == open || entry.path == std::filesystem::path(open)) continue;
      if (std::filesystem::remove(entry.path, error)) {
        spdlog::info("recording {} deleted ([record] max_total_mb = {})", entry.path.string(),
                     options_.config.max_total_mb);
        total -= entry.bytes;
        ++deleted_;
      }
    }
  }

  RecorderOptions options_;
  std::unique_ptr<mcap::McapWriter> writer_;
  mcap::RobotChannels channels_;
  std::int64_t opened_ns_ = 0;
  std::int64_t last_chunk_ns_ = 0;
  std::int64_t last_disk_check_ns_ = 0;
  std::int64_t last_attempt_ns_ = 0;
  std::uint64_t sequence_ = 0;
  std::uint64_t closed_bytes_ = 0;
  mutable std::mutex file_mutex_;
  std::string file_;
};

Recorder::Recorder(const RecorderOptions& options)
    : options_(options),
      reads_(static_cast<std::size_t>(options.config.lidar_queue)),
      frames_(static_cast<std::size_t>(options.config.can_queue)),
      outcomes_(256),
      writer_(std::make_unique<Writer>(options)) {}

Recorder::~Recorder() { (void)Close(); }

Result<std::unique_ptr<Recorder>> Recorder::Start(const RecorderOptions& options) {
  std::unique_ptr<Recorder> recorder(new Recorder(options));
  if (Status s = recorder->writer_->Open(MonotonicNowNs()); !s) return s.error();
  recorder->thread_ = std::thread([r = recorder.get()] { r->Run(); });
  return recorder;
}

template <class Queue, class Item>
void Recorder::Push(Queue& queue, const Item& item) {
  if (options_.lossless) {
    while (!queue.has_room() && !stop_.load(std::memory_order_relaxed)) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  (void)queue.try_push(item);  // a full ring drops it (counted by the ring)
}

std::unique_ptr<m10p::ByteSource> Recorder::WrapLidar(std::unique_ptr<m10p::ByteSource> source) {
  return std::make_unique<RecordingByteSource>(std::move(source), *this);
}

std::unique_ptr<can_odom::CanFrameSource> Recorder::WrapCan(
    std::unique_ptr<can_odom::CanFrameSource> source) {
  return std::make_unique<RecordingFrameSource>(std::move(source), *this);
}

void Recorder::RecordRead(std::span<const std::uint8_t> bytes, std::int64_t stamp_ns) {
  while (!bytes.empty()) {
    const std::size_t n = std::min(bytes.size(), RecordedRead::kMaxBytes);
    outgoing_.stamp_ns = stamp_ns;
    outgoing_.bytes = static_cast<std::uint32_t>(n);
    std::copy_n(bytes.begin(), n, outgoing_.data.begin());
    Push(reads_, outgoing_);
    bytes = bytes.subspan(n);
  }
}

void Recorder::RecordFrame(const can_odom::CanFrame& frame) { Push(frames_, frame); }

void Recorder::OnScan(const ScanOutcome& outcome, const LaserScan& scan,
                      const slam::ParticleFilter& filter) {
  static_cast<void>(scan);
  static_cast<void>(filter);
  if (options_.config.outputs) Push(outcomes_, outcome);
}

void Recorder::RecordStatus(const std::string& line, bool degraded) {
  if (!options_.config.outputs) return;
  const std::lock_guard<std::mutex> lock(status_mutex_);
  if (statuses_.size() >= kMaxQueuedStatuses) {
    ++status_drops_;
    return;
  }
  statuses_.emplace_back(line, degraded);
}

void Recorder::Run() {
  if (options_.on_thread_start) options_.on_thread_start();
  RecordedRead read;
  can_odom::CanFrame frame;
  ScanOutcome outcome;
  std::int64_t newest_input_ns = 0;  // outputs of a replay are stamped on its own clock
  std::vector<std::pair<std::string, bool>> statuses;
  for (;;) {
    const bool stopping = stop_.load(std::memory_order_acquire);
    const std::int64_t now_ns = MonotonicNowNs();
    const bool ready = writer_->Ready(now_ns);
    std::uint64_t handled = 0;
    while (reads_.try_pop(read)) {
      newest_input_ns = std::max(newest_input_ns, read.stamp_ns);
      if (ready) {
        writer_->Write(&mcap::RobotChannels::lidar, read.stamp_ns,
                       std::span(read.data).first(read.bytes));
      } else {
        writer_->paused_drops_.fetch_add(1, std::memory_order_relaxed);
      }
      ++handled;
    }
    while (frames_.try_pop(frame)) {
      newest_input_ns = std::max(newest_input_ns, frame.stamp_ns);
      if (ready) {
        std::array<std::uint8_t, mcap::kMaxCanPayloadBytes> payload{};
        const std::size_t n = mcap::EncodeCanFrame(frame, payload);
        writer_->Write(&mcap::RobotChannels::can, frame.stamp_ns, std::span(payload).first(n));
      } else {
        writer_->paused_drops_.fetch_add(1, std::memory_order_relaxed);
      }
      ++handled;
    }
    while (outcomes_.try_pop(outcome)) {
      if (!ready) continue;
      const std::string pose =
          mcap::PoseInFrameJson(outcome.stamp_ns, mcap::kMapFrame, outcome.map_pose);
      writer_->Write(&mcap::RobotChannels::pose, outcome.stamp_ns, Bytes(pose));
      const std::string tf = mcap::FrameTransformJson(outcome.stamp_ns, mcap::kMapFrame,
                                                      mcap::kBaseFrame, outcome.map_pose);
      writer_->Write(&mcap::RobotChannels::tf, outcome.stamp_ns, Bytes(tf));
      const std::string factor = mcap::DegeneracyFactorJson(
          outcome.stamp_ns, outcome.factor, outcome.neff, outcome.updated, outcome.updates);
      writer_->Write(&mcap::RobotChannels::factor, outcome.stamp_ns, Bytes(factor));
      ++handled;
    }
    {
      const std::lock_guard<std::mutex> lock(status_mutex_);
      statuses.assign(statuses_.begin(), statuses_.end());
      statuses_.clear();
    }
    for (const auto& [line, degraded] : statuses) {
      if (!ready) continue;
      const std::string log = mcap::LogJson(
          newest_input_ns, degraded ? mcap::LogLevel::kWarning : mcap::LogLevel::kInfo, line,
          "doa-slamd");
      writer_->Write(&mcap::RobotChannels::status, newest_input_ns, Bytes(log));
    }
    writer_->Tick(now_ns);
    writer_->bytes_.store(writer_->total_bytes(), std::memory_order_relaxed);
    if (stopping) break;
    // Nothing queued: the rings fill at ≤ 60 kB/s, a 20 ms nap keeps them far from full.
    if (handled == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (Status s = writer_->CloseFile(); !s) {
    ++writer_->errors_;
    spdlog::error("{}", s.error().message);
  }
  writer_->bytes_.store(writer_->total_bytes(), std::memory_order_relaxed);
}

Status Recorder::Close() {
  if (closed_.exchange(true)) return Status::Ok();
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  return writer_->errors_.load() == 0 ? Status::Ok()
                                      : Status(Error{"[record] the recording had write errors"});
}

std::string Recorder::current_file() const { return writer_->file(); }

std::string Recorder::StatusFields() const {
  std::uint64_t status_drops = 0;
  {
    const std::lock_guard<std::mutex> lock(const_cast<std::mutex&>(status_mutex_));
    status_drops = status_drops_;
  }
  const std::string file = writer_->file();
  const char* state = writer_->paused_.load() ? "paused" : file.empty() ? "failed" : "on";
  if (closed_.load()) state = "closed";
  return fmt::format(
      " record={} record_file={} record_files={} record_mb={:.3f} record_drops={} "
      "record_paused_drops={} record_deleted={} record_errors={}",
      state, file.empty() ? "-" : EscapeValue(file), writer_->files_.load(),
      static_cast<double>(writer_->bytes_.load()) / (1024.0 * 1024.0),
      reads_.drops() + frames_.drops() + outcomes_.drops() + status_drops,
      writer_->paused_drops_.load(), writer_->deleted_.load(), writer_->errors_.load());
}

}  // namespace doa::daemon
