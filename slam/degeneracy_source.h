// Where the degeneracy factor a comes from, one interface for every source: `off` (a = 0, exactly
// GMapping), `hessian` (a rule on the scan matcher's Hessian, Switch-SLAM style), `oracle`
// (simulation only: the ground-truth label) and, in nn/, `network` (the DOA agent).
// Sources may keep history (the network needs the previous update); Reset() forgets it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.h"
#include "slam/update_record.h"

namespace doa::slam {

class DegeneracySource {
 public:
  virtual ~DegeneracySource() = default;
  // a ∈ [0, 1] for this update; larger = more degenerate = pull p_z further toward p_u.
  virtual double FactorFor(const UpdateRecord& update) = 0;
  virtual std::string_view Name() const = 0;
  virtual void Reset() {}
};

// a ≡ 0: the filter is exactly GMapping.
class OffSource final : public DegeneracySource {
 public:
  double FactorFor(const UpdateRecord&) override { return 0.0; }
  std::string_view Name() const override { return "off"; }
};

// a ≡ constant, whatever the scene: for sweeps of the fusion over a (slam/README.md).
class ConstantSource final : public DegeneracySource {
 public:
  explicit ConstantSource(double a) : a_(a) {}
  double FactorFor(const UpdateRecord&) override { return a_; }
  std::string_view Name() const override { return "constant"; }

 private:
  double a_;
};

// Switch-SLAM-style rule from the eigenvalues of the matching cost's Hessian (paper Section VI-C:
// "normalise, invert, and correct the factor by adding 1"). With H the mean over particles of the
// translational 2×2 block of the cost Hessian and λmin ≤ λmax its eigenvalues (clamped at 0):
//   f = 1 − λmin / λmax            (0: equally constrained in x and y, 1: one direction free)
//   a = f when f > threshold, else 0.
// Needs MatcherConfig::compute_hessian (doa-offline switches it on for this source).
class HessianSource final : public DegeneracySource {
 public:
  explicit HessianSource(double threshold = 0.7) : threshold_(threshold) {}
  double FactorFor(const UpdateRecord& update) override;
  std::string_view Name() const override { return "hessian"; }
  // f above, exposed for tests and the detection metric.
  static double NormalisedDegeneracy(const UpdateRecord& update);

 private:
  double threshold_;
};

// One row of a simulator's labels.csv (docs/replay-format.md). The filter does no file I/O: the
// tools read the file with sim::ReadLabelsCsv (or label the simulator's frames directly).
struct DegeneracyLabel {
  std::int64_t stamp_ns = 0;
  bool degenerate = false;
  double eigen_ratio = 0.0;
};

// Simulation only: a = degenerate_factor when the label nearest in time to the update says
// degenerate, else 0. Labels further than max_gap_ns from the update count as not degenerate.
class OracleSource final : public DegeneracySource {
 public:
  explicit OracleSource(std::vector<DegeneracyLabel> labels, double degenerate_factor = 0.9,
                        std::int64_t max_gap_ns = 500'000'000);
  double FactorFor(const UpdateRecord& update) override;
  std::string_view Name() const override { return "oracle"; }

 private:
  std::vector<DegeneracyLabel> labels_;
  double degenerate_factor_;
  std::int64_t max_gap_ns_;
};

// Construction parameters for any source, so a tool can build one from a name.
struct DegeneracySourceOptions {
  double hessian_threshold = 0.7;
  // oracle: the labels of the run, read by the caller; no value = no labels file given.
  std::optional<std::vector<DegeneracyLabel>> oracle_labels;
  double oracle_factor = 0.9;
  double constant_factor = 1.0;  // constant
  std::string weights_path;      // network (nn/)
};

using DegeneracySourceFactory =
    std::function<Result<std::unique_ptr<DegeneracySource>>(const DegeneracySourceOptions&)>;

struct DegeneracySourceEntry {
  std::string_view name;
  DegeneracySourceFactory make;
  bool needs_hessian = false;  // the filter must run with MatcherConfig::compute_hessian
};

// The built-in sources: off, constant, hessian, oracle. A tool appends its own (e.g. nn's
// `network`).
std::vector<DegeneracySourceEntry> BuiltinDegeneracySources();

// Finds `name` in `entries`; the error lists the known names.
Result<const DegeneracySourceEntry*> FindDegeneracySource(
    const std::vector<DegeneracySourceEntry>& entries, std::string_view name);

}  // namespace doa::slam
