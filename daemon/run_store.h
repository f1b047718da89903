// Where each run of the daemon keeps its files: STATE_DIR/runs/NNNNNN/ (map.yaml +
// map-<gen>.pgm, trajectory.tum, resume.state, status.log), one folder per start, never
// written by a later run; STATE_DIR/latest points at the newest. A clean stop (SIGTERM, input
// ended, everything saved) leaves a `clean-stop` file in its folder; a run without it ended by
// a crash, a kill or a power loss, and the next start may resume from it (resume_state.h).
// At most keep_runs folders are kept: the oldest go first, never the current one nor the one
// resumed from.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/result.h"

namespace doa::daemon {

class RunStore {
 public:
  // Finds the earlier runs, creates the next run's folder and points `latest` at it.
  static Result<RunStore> Open(const std::string& state_dir);

  std::uint64_t run_id() const { return run_id_; }
  const std::string& run_dir() const { return run_dir_; }
  std::string RunName(std::uint64_t id) const;  // "000042"
  std::string RunDir(std::uint64_t id) const;

  // The newest resume.state written since the last clean stop (nullopt after a clean stop, or
  // when no run since then saved one): the run it belongs to.
  std::optional<std::uint64_t> ResumableRun() const;
  static constexpr const char* kResumeFile = "resume.state";
  static constexpr const char* kCleanStopFile = "clean-stop";

  // Removes the oldest run folders so that at most keep_runs remain (`keep` is never removed);
  // returns how many went.
  std::size_t Prune(std::size_t keep_runs, std::optional<std::uint64_t> keep);

  // Records that this run stopped cleanly (after its final save).
  Status MarkCleanStop(const std::string& reason) const;

 private:
  RunStore(std::string state_dir, std::vector<std::uint64_t> earlier, std::uint64_t run_id);
  std::string state_dir_;
  std::vector<std::uint64_t> earlier_;  // ascending
  std::uint64_t run_id_;
  std::string run_dir_;
};

}  // namespace doa::daemon
