#include "slam/beam_selection.h"

#include <algorithm>
#include <cmath>

namespace doa::slam {

namespace {

// A normal is perpendicular to the chord between the nearest endpoints at least this far before
// and after the beam along the scan (long enough that range noise does not turn it); a step
// between consecutive endpoints longer than kMaxGapM is a discontinuity the chord must not cross.
constexpr float kChordHalfLengthM = 0.10F;
constexpr float kMaxGapM = 0.25F;
// Normal-space sampling: directions mod π in bins of 15°, plus one bin for beams without a
// normal (discontinuities, isolated returns).
constexpr int kNormalBins = 12;
constexpr double kPi = 3.14159265358979323846;

float Dist2(const BeamSelectionScratch& s, std::uint32_t i, std::uint32_t j) {
  const float dx = s.x[i] - s.x[j];
  const float dy = s.y[i] - s.y[j];
  return dx * dx + dy * dy;
}

// Surface normals at the usable endpoints [0, n), from chords along the scan.
void EstimateNormals(std::uint32_t n, BeamSelectionScratch& s) {
  const float half2 = kChordHalfLengthM * kChordHalfLengthM;
  const float gap2 = kMaxGapM * kMaxGapM;
  for (std::uint32_t b = 0; b < n; ++b) {
    s.has_normal[b] = false;
    std::uint32_t back = b;
    bool back_ok = false;
    while (back > 0 && Dist2(s, back - 1, back) <= gap2) {
      --back;
      if (Dist2(s, back, b) >= half2) {
        back_ok = true;
        break;
      }
    }
    if (!back_ok) continue;
    std::uint32_t fwd = b;
    bool fwd_ok = false;
    while (fwd + 1 < n && Dist2(s, fwd + 1, fwd) <= gap2) {
      ++fwd;
      if (Dist2(s, fwd, b) >= half2) {
        fwd_ok = true;
        break;
      }
    }
    if (!fwd_ok) continue;
    const float tx = s.x[fwd] - s.x[back];
    const float ty = s.y[fwd] - s.y[back];
    const float norm = std::sqrt(tx * tx + ty * ty);
    if (!(norm > 0.0F)) continue;
    s.normal_x[b] = -ty / norm;
    s.normal_y[b] = tx / norm;
    s.has_normal[b] = true;
  }
}

// Keeps the first usable beam of every endpoint cell of size cell_m (all of them for
// cell_m <= 0); returns how many, their indices in s.kept.
std::uint32_t OnePerCell(std::uint32_t n, double cell_m, BeamSelectionScratch& s) {
  if (!(cell_m > 0.0)) {
    for (std::uint32_t i = 0; i < n; ++i) s.kept[i] = i;
    return n;
  }
  constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  const std::size_t slots = s.cell_keys.size();  // a power of two, ≥ 2·beams
  std::fill(s.cell_keys.begin(), s.cell_keys.end(), kEmpty);
  const double inv = 1.0 / cell_m;
  std::uint32_t kept = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto cx = static_cast<std::int64_t>(std::floor(static_cast<double>(s.x[i]) * inv));
    const auto cy = static_cast<std::int64_t>(std::floor(static_cast<double>(s.y[i]) * inv));
    const std::uint64_t key =
        (static_cast<std::uint64_t>(cx) << 32) ^ (static_cast<std::uint64_t>(cy) & 0xFFFFFFFFULL);
    std::size_t slot = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> 52) & (slots - 1);
    while (s.cell_keys[slot] != kEmpty && s.cell_keys[slot] != key) slot = (slot + 1) & (slots - 1);
    if (s.cell_keys[slot] == key) continue;
    s.cell_keys[slot] = key;
    s.kept[kept++] = i;
  }
  return kept;
}

int NormalBin(const BeamSelectionScratch& s, std::uint32_t i) {
  if (!s.has_normal[i]) return kNormalBins;
  double angle = std::atan2(static_cast<double>(s.normal_y[i]), static_cast<double>(s.normal_x[i]));
  if (angle < 0.0) angle += kPi;  // direction mod π
  const int bin = static_cast<int>(angle * (kNormalBins / kPi));
  return std::clamp(bin, 0, kNormalBins - 1);
}

// Normal-space sampling of s.kept[0, count) down to `cap` beams: every bin gets an equal share
// (water-filling: a bin with fewer beams than the share keeps them all and the rest is shared
// among the others), each bin's beams taken evenly along the scan. Writes the chosen positions
// (indices into s.kept) in scan order to s.order; returns how many.
std::uint32_t SampleNormalSpace(std::uint32_t count, std::uint32_t cap, BeamSelectionScratch& s) {
  constexpr int kBins = kNormalBins + 1;
  std::array<std::uint32_t, kBins> size{};
  for (std::uint32_t k = 0; k < count; ++k)
    ++size[static_cast<std::size_t>(NormalBin(s, s.kept[k]))];
  // Water level: the largest share L with Σ min(size, L) ≤ cap.
  std::array<std::uint32_t, kBins> quota{};
  std::uint32_t remaining = cap;
  int open = 0;
  for (std::uint32_t v : size) open += v > 0 ? 1 : 0;
  std::array<bool, kBins> done{};
  while (open > 0 && remaining > 0) {
    const std::uint32_t share =
        std::max<std::uint32_t>(remaining / static_cast<std::uint32_t>(open), 1);
    bool progressed = false;
    for (int b = 0; b < kBins && remaining > 0; ++b) {
      const auto bi = static_cast<std::size_t>(b);
      if (done[bi] || size[bi] == 0) continue;
      const std::uint32_t give = std::min({share, size[bi] - quota[bi], remaining});
      quota[bi] += give;
      remaining -= give;
      progressed = progressed || give > 0;
      if (quota[bi] == size[bi]) {
        done[bi] = true;
        --open;
      }
    }
    if (!progressed) break;
  }
  // Within a bin, take positions floor((j + ½)·size/quota) of its beams in scan order.
  std::array<std::uint32_t, kBins> seen{};
  std::array<std::uint32_t, kBins> taken{};
  std::uint32_t chosen = 0;
  for (std::uint32_t k = 0; k < count; ++k) {
    const auto b = static_cast<std::size_t>(NormalBin(s, s.kept[k]));
    const std::uint32_t position = seen[b]++;
    if (taken[b] >= quota[b]) continue;
    const auto next =
        static_cast<std::uint32_t>((2 * static_cast<std::uint64_t>(taken[b]) + 1) * size[b] /
                                   (2 * static_cast<std::uint64_t>(quota[b])));
    if (position != next) continue;
    ++taken[b];
    s.order[chosen++] = k;
  }
  return chosen;
}

}  // namespace

void SelectBeams(const LaserScan& scan, const RangeLimits& limits, const FilterConfig& config,
                 BeamSelectionScratch& s, SelectedBeams& out) {
  const BeamSelectionConfig& bc = config.beams;
  // Usable returns (GMapping: 0 < r ≤ usable range, every (lskip+1)-th beam).
  const std::uint32_t stride = static_cast<std::uint32_t>(config.matcher.lskip + 1);
  const std::uint32_t beams = std::min<std::uint32_t>(scan.beam_count, LaserScan::kMaxBeams);
  std::uint32_t n = 0;
  for (std::uint32_t i = 0; i < beams; i += stride) {
    const double r = static_cast<double>(scan.range_m[i]);
    if (!(r > 0.0) || !(r <= limits.max_urange_m)) continue;
    const double a = static_cast<double>(scan.angle_rad[i]);
    s.beam[n] = i;
    s.x[n] = static_cast<float>(r * std::cos(a));
    s.y[n] = static_cast<float>(r * std::sin(a));
    ++n;
  }
  out.usable = n;
  EstimateNormals(n, s);
  const std::uint32_t kept = OnePerCell(n, bc.one_per_cell_m, s);
  out.one_per_cell = kept;

  // The scan's information from the one-per-cell normals: what the geometry constrains,
  // counted per surface cell rather than per beam.
  double sxx = 0.0;
  double sxy = 0.0;
  double syy = 0.0;
  std::uint32_t normals = 0;
  for (std::uint32_t k = 0; k < kept; ++k) {
    const std::uint32_t i = s.kept[k];
    if (!s.has_normal[i]) continue;
    const double nx = static_cast<double>(s.normal_x[i]);
    const double ny = static_cast<double>(s.normal_y[i]);
    sxx += nx * nx;
    sxy += nx * ny;
    syy += ny * ny;
    ++normals;
  }
  out.information = InformationFromNormalTensor(sxx, sxy, syy, normals);

  const double free_back_m = config.matcher.free_cell_ratio * config.delta_m;
  out.match.count = 0;
  const auto cap = static_cast<std::uint32_t>(bc.match_beams);
  if (cap == 0 || kept <= cap) {
    for (std::uint32_t k = 0; k < kept; ++k)
      out.match.Add(scan, s.beam[s.kept[k]], free_back_m, config.delta_m);
  } else {
    const std::uint32_t chosen = SampleNormalSpace(kept, cap, s);
    for (std::uint32_t j = 0; j < chosen; ++j) {
      out.match.Add(scan, s.beam[s.kept[s.order[j]]], free_back_m, config.delta_m);
    }
  }
  out.coarse.count = 0;
  const auto coarse_stride = static_cast<std::uint32_t>(std::max(bc.coarse_stride, 1));
  for (std::uint32_t k = 0; k < out.match.count; k += coarse_stride) {
    const std::uint32_t c = out.coarse.count++;
    out.coarse.hit_x[c] = out.match.hit_x[k];
    out.coarse.hit_y[c] = out.match.hit_y[k];
    out.coarse.free_x[c] = out.match.free_x[k];
    out.coarse.free_y[c] = out.match.free_y[k];
    out.coarse.cell_x[c] = out.match.cell_x[k];
    out.coarse.cell_y[c] = out.match.cell_y[k];
  }
  out.coarse.cell_m = out.match.cell_m;
}

}  // namespace doa::slam
