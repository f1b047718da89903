// The particles' ancestry: one node per particle per map registration, linked to the node it
// descends from, reference counted so resampled copies share their history and dead branches
// are recycled. Walking a particle's chain gives its whole path (GMapping's TNode tree).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/pose2d.h"

namespace doa::slam {

struct TrajectoryNode {
  Pose2D pose;
  std::uint32_t registration = 0;  // 0 = the first scan, then one per update
  std::uint32_t refs = 0;
  TrajectoryNode* parent = nullptr;
  TrajectoryNode* next_free = nullptr;
};

class TrajectoryTree {
 public:
  TrajectoryTree() = default;
  TrajectoryTree(const TrajectoryTree&) = delete;
  TrajectoryTree& operator=(const TrajectoryTree&) = delete;

  // A new node (refs = 1) whose parent gains a reference.
  TrajectoryNode* Add(TrajectoryNode* parent, const Pose2D& pose, std::uint32_t registration);
  static void Retain(TrajectoryNode* node) {
    if (node != nullptr) ++node->refs;
  }
  // Drops one reference; frees the node and, in turn, ancestors nobody else holds.
  void Release(TrajectoryNode* node);

  std::size_t NodesInUse() const { return in_use_; }

 private:
  std::vector<std::vector<TrajectoryNode>> blocks_;
  TrajectoryNode* free_ = nullptr;
  std::size_t in_use_ = 0;
};

}  // namespace doa::slam
