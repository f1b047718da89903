// Which beams of a scan each part of an update uses, chosen from the scan's geometry (issue 22):
// an M10P revolution has ~1667 beams, ten times a CARMEN laser's, and most of them are
// redundant — a wall a metre away is hit ~13 times per 5 cm cell — while the few that see a
// door frame or a corner are the only ones that constrain a corridor's axis. A stride thins
// both alike; this selection thins the redundant ones.
//
//  - match set (hill climbing, the fused pose's score, the likelihood): at most one beam per
//    endpoint cell (laser frame), then, when more than `match_beams` remain, normal-space
//    sampling (Rusinkiewicz & Levoy 2001): the beams are binned by the direction of their
//    surface normal and every bin keeps an equal share, so a rare direction — the one beams
//    that constrain a corridor along its axis — keeps all its beams while the walls give up
//    theirs. Range discontinuities (no normal) form a bin of their own.
//  - coarse set: every `coarse_stride`-th beam of the match set, for the hill climbing's large
//    first steps (slam/scan_matcher.h).
//  - the scan's information (slam/scan_information.h), from the normals of the one-per-cell set.
// Registration thins only the free-space rays and keeps every hit (slam/scan_registration.h).
// Deterministic, allocation-free, O(beams).
#pragma once

#include <array>
#include <cstdint>

#include "common/laser_scan.h"
#include "slam/filter_config.h"
#include "slam/scan_information.h"
#include "slam/scan_matcher.h"

namespace doa::slam {

struct SelectedBeams {
  BeamSet match;
  BeamSet coarse;
  ScanInformation information;
  std::uint32_t usable = 0;  // returns within the usable range (after lskip)
  std::uint32_t one_per_cell = 0;
};

// Scratch space of the selection (kept by the caller so the per-scan path does not allocate).
struct BeamSelectionScratch {
  std::array<std::uint32_t, LaserScan::kMaxBeams> beam{};  // usable beam → scan index
  std::array<float, LaserScan::kMaxBeams> x{};             // its endpoint, laser frame
  std::array<float, LaserScan::kMaxBeams> y{};
  std::array<float, LaserScan::kMaxBeams> normal_x{};
  std::array<float, LaserScan::kMaxBeams> normal_y{};
  std::array<bool, LaserScan::kMaxBeams> has_normal{};
  std::array<std::uint32_t, LaserScan::kMaxBeams> kept{};  // one per cell: indices into the above
  std::array<std::uint32_t, LaserScan::kMaxBeams> order{};
  std::array<std::uint64_t, 2 * LaserScan::kMaxBeams> cell_keys{};  // open addressing
};

void SelectBeams(const LaserScan& scan, const RangeLimits& limits, const FilterConfig& config,
                 BeamSelectionScratch& scratch, SelectedBeams& out);

}  // namespace doa::slam
