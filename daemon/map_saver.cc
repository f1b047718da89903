#include "daemon/map_saver.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <utility>

#include "common/atomic_file.h"
#include "common/monotonic_clock.h"
#include "common/tum_trajectory.h"
#include "daemon/control_protocol.h"
#include "daemon/resume_state.h"
#include "daemon/run_store.h"

namespace doa::daemon {

std::string OneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

MapSaver::MapSaver(MapSaverOptions options, MapStore& store, DiskWriter& disk, ReplyFn reply)
    : options_(std::move(options)), store_(store), disk_(disk), reply_(std::move(reply)) {}

std::optional<std::string> MapSaver::Request(
    ClientId client, const std::string& path, std::int64_t now_ns,
    const std::function<std::uint64_t()>& request_snapshot) {
  Result<std::string> stem = ResolveSaveMapPath(options_.state_dir, path);
  if (!stem.ok()) {
    ++save_map_refused_;
    return "error " + OneLine(stem.error().message);
  }
  const std::int64_t interval_ns = SecondsToNs(options_.save_map_min_interval_s);
  if (last_request_ns_ != 0 && now_ns - last_request_ns_ < interval_ns) {
    ++save_map_refused_;
    return fmt::format("error save-map refused: at most one per {:.1f} s (retry in {:.1f} s)",
                       options_.save_map_min_interval_s,
                       NsToSeconds(last_request_ns_ + interval_ns - now_ns));
  }
  if (requests_.size() >= options_.max_pending_saves) {
    ++save_map_refused_;
    return fmt::format("error save-map refused: {} saves pending", requests_.size());
  }
  last_request_ns_ = now_ns;
  requests_.push_back({client, *stem, request_snapshot(), 0});
  return std::nullopt;
}

Status MapSaver::SaveRun(const MapSnapshot& snapshot) {
  Result<std::string> saved = store_.Save(snapshot.image);
  if (!saved.ok()) return saved.error();
  if (options_.write_trajectory) {
    if (Status s = WriteTumFile(options_.run_dir + "/trajectory.tum", snapshot.trajectory); !s) {
      return s;
    }
  }
  if (snapshot.tiles.tile_count > 0) {
    Result<std::string> bytes = EncodeResumeState(snapshot.tiles, snapshot.point);
    if (!bytes.ok()) return bytes.error();
    if (Status s = WriteFileAtomically(options_.run_dir + "/" + RunStore::kResumeFile, *bytes);
        !s) {
      return s;
    }
  }
  return Status::Ok();
}

void MapSaver::Serve(const std::shared_ptr<const MapSnapshot>& snapshot) {
  if (periodic_request_ != 0 && snapshot->request >= periodic_request_) {
    periodic_request_ = 0;
    if (periodic_ticket_ != 0) {
      ++saves_skipped_;  // the last one is still being written: the disk is slow or full
    } else {
      MapStore* store = &store_;
      std::optional<std::uint64_t> ticket = disk_.Submit([this, snapshot, store] {
        if (Status s = SaveRun(*snapshot); !s) return Result<std::string>(s.error());
        return Result<std::string>(std::to_string(store->generation()));
      });
      if (ticket) {
        periodic_ticket_ = *ticket;
      } else {
        ++saves_skipped_;
      }
    }
  }
  for (SaveRequest& request : requests_) {
    if (request.ticket != 0 || request.request > snapshot->request) continue;
    const std::string stem = request.path;
    std::optional<std::uint64_t> ticket =
        disk_.Submit([snapshot, stem] { return SaveMapPair(stem, snapshot->image); });
    if (ticket) {
      request.ticket = *ticket;
    } else {
      reply_(request.client, "error save-map refused: the disk is busy");
      request.ticket = kAnswered;
    }
  }
  std::erase_if(requests_, [](const SaveRequest& request) { return request.ticket == kAnswered; });
}

void MapSaver::CollectDone() {
  for (DiskWriter::Done& done : disk_.TakeDone()) {
    if (done.ticket == periodic_ticket_) {
      periodic_ticket_ = 0;
      if (done.result.ok()) {
        ++maps_saved_;
        map_generation_ = std::stoull(*done.result);
        last_save_error_.clear();
        spdlog::debug("map saved: {} generation {}", store_.yaml_path(), map_generation_);
      } else {
        ++save_failures_;
        // Logged when it changes, not every period of a full disk.
        if (done.result.error().message != last_save_error_) {
          spdlog::error("saving the map: {} (the last committed map stays)",
                        done.result.error().message);
        }
        last_save_error_ = done.result.error().message;
      }
      continue;
    }
    for (SaveRequest& request : requests_) {
      if (request.ticket != done.ticket) continue;
      if (done.result.ok()) {
        spdlog::info("map saved on request: {}", *done.result);
        reply_(request.client, "ok saved=" + EscapeValue(*done.result));
      } else {
        reply_(request.client, "error " + OneLine(done.result.error().message));
      }
      request.ticket = kAnswered;
    }
  }
  std::erase_if(requests_, [](const SaveRequest& request) { return request.ticket == kAnswered; });
}

void MapSaver::Flush(const std::shared_ptr<const MapSnapshot>& snapshot) {
  for (SaveRequest& request : requests_) request.request = 0;
  periodic_request_ = 0;
  Serve(snapshot);
  disk_.WaitIdle();
  CollectDone();
}

Status MapSaver::SaveFinal(const MapSnapshot& snapshot) {
  Status saved = SaveRun(snapshot);
  if (saved.ok()) {
    map_generation_ = store_.generation();
    ++maps_saved_;
  }
  return saved;
}

}  // namespace doa::daemon
