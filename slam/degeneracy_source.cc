#include "slam/degeneracy_source.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace doa::slam {

double HessianSource::NormalisedDegeneracy(const UpdateRecord& update) {
  if (update.particles.empty()) return 0.0;
  Eigen::Matrix2d h = Eigen::Matrix2d::Zero();
  for (const ParticleRecord& p : update.particles) h += p.match_hessian.topLeftCorner<2, 2>();
  h /= static_cast<double>(update.particles.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(h, Eigen::EigenvaluesOnly);
  const double lmin = std::max(solver.eigenvalues()(0), 0.0);
  const double lmax = std::max(solver.eigenvalues()(1), 0.0);
  // No curvature at all (no match): nothing constrains the pose, fully degenerate.
  if (!(lmax > 0.0)) return 1.0;
  return 1.0 - lmin / lmax;
}

double HessianSource::FactorFor(const UpdateRecord& update) {
  const double f = NormalisedDegeneracy(update);
  return f > threshold_ ? f : 0.0;
}

OracleSource::OracleSource(std::vector<DegeneracyLabel> labels, double degenerate_factor,
                           std::int64_t max_gap_ns)
    : labels_(std::move(labels)), degenerate_factor_(degenerate_factor), max_gap_ns_(max_gap_ns) {
  std::stable_sort(labels_.begin(), labels_.end(),
                   [](const auto& a, const auto& b) { return a.stamp_ns < b.stamp_ns; });
}

double OracleSource::FactorFor(const UpdateRecord& update) {
  if (labels_.empty()) return 0.0;
  const auto it =
      std::lower_bound(labels_.begin(), labels_.end(), update.stamp_ns,
                       [](const DegeneracyLabel& l, std::int64_t t) { return l.stamp_ns < t; });
  const DegeneracyLabel* nearest = nullptr;
  if (it != labels_.end()) nearest = &*it;
  if (it != labels_.begin()) {
    const DegeneracyLabel* before = &*(it - 1);
    if (nearest == nullptr ||
        update.stamp_ns - before->stamp_ns < nearest->stamp_ns - update.stamp_ns) {
      nearest = before;
    }
  }
  if (std::llabs(nearest->stamp_ns - update.stamp_ns) > max_gap_ns_) return 0.0;
  return nearest->degenerate ? degenerate_factor_ : 0.0;
}

std::vector<DegeneracySourceEntry> BuiltinDegeneracySources() {
  std::vector<DegeneracySourceEntry> entries;
  entries.push_back(
      {"off",
       [](const DegeneracySourceOptions&) -> Result<std::unique_ptr<DegeneracySource>> {
         return std::unique_ptr<DegeneracySource>(std::make_unique<OffSource>());
       },
       false});
  entries.push_back(
      {"constant",
       [](const DegeneracySourceOptions& o) -> Result<std::unique_ptr<DegeneracySource>> {
         if (!(o.constant_factor >= 0.0 && o.constant_factor <= 1.0)) {
           return Error{
               fmt::format("constant factor must be in [0, 1] (got {})", o.constant_factor)};
         }
         return std::unique_ptr<DegeneracySource>(
             std::make_unique<ConstantSource>(o.constant_factor));
       },
       false});
  entries.push_back(
      {"hessian",
       [](const DegeneracySourceOptions& o) -> Result<std::unique_ptr<DegeneracySource>> {
         if (!(o.hessian_threshold >= 0.0 && o.hessian_threshold <= 1.0)) {
           return Error{
               fmt::format("hessian threshold must be in [0, 1] (got {})", o.hessian_threshold)};
         }
         return std::unique_ptr<DegeneracySource>(
             std::make_unique<HessianSource>(o.hessian_threshold));
       },
       true});
  entries.push_back(
      {"oracle",
       [](const DegeneracySourceOptions& o) -> Result<std::unique_ptr<DegeneracySource>> {
         if (!o.oracle_labels.has_value()) {
           return Error{"the oracle source needs a labels file (labels.csv of a simulated run)"};
         }
         if (!(o.oracle_factor >= 0.0 && o.oracle_factor <= 1.0)) {
           return Error{fmt::format("oracle factor must be in [0, 1] (got {})", o.oracle_factor)};
         }
         return std::unique_ptr<DegeneracySource>(
             std::make_unique<OracleSource>(*o.oracle_labels, o.oracle_factor));
       },
       false});
  return entries;
}

Result<const DegeneracySourceEntry*> FindDegeneracySource(
    const std::vector<DegeneracySourceEntry>& entries, std::string_view name) {
  std::string known;
  for (const DegeneracySourceEntry& e : entries) {
    if (e.name == name) return &e;
    known += known.empty() ? "" : "|";
    known += e.name;
  }
  return Error{fmt::format("unknown degeneracy source '{}' (known: {})", name, known)};
}

}  // namespace doa::slam
