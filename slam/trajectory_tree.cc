#include "slam/trajectory_tree.h"

namespace doa::slam {

namespace {
constexpr std::size_t kNodesPerBlock = 1024;
}

TrajectoryNode* TrajectoryTree::Add(TrajectoryNode* parent, const Pose2D& pose,
                                    std::uint32_t registration) {
  if (free_ == nullptr) {
    blocks_.emplace_back(kNodesPerBlock);
    for (TrajectoryNode& node : blocks_.back()) {
      node.next_free = free_;
      free_ = &node;
    }
  }
  TrajectoryNode* node = free_;
  free_ = node->next_free;
  node->next_free = nullptr;
  node->pose = pose;
  node->registration = registration;
  node->refs = 1;
  node->parent = parent;
  Retain(parent);
  ++in_use_;
  return node;
}

void TrajectoryTree::Release(TrajectoryNode* node) {
  // Iterative, so a long chain freed at once cannot overflow the stack.
  while (node != nullptr && --node->refs == 0) {
    TrajectoryNode* parent = node->parent;
    node->parent = nullptr;
    node->next_free = free_;
    free_ = node;
    --in_use_;
    node = parent;
  }
}

}  // namespace doa::slam
