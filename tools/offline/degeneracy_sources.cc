// The --doa table. A module that provides a source appends one entry here
// (name, factory, needs_hessian) and links its library to doa-offline. The oracle's labels are
// read here, with the simulator's reader (the filter reads no files).
#include "nn/factor_source/network_source.h"
#include "sim/labels_csv.h"
#include "tools/offline/offline_options.h"

namespace doa::offline {

std::vector<slam::DegeneracySourceEntry> DegeneracySources() {
  std::vector<slam::DegeneracySourceEntry> entries = slam::BuiltinDegeneracySources();
  for (slam::DegeneracySourceEntry& e : nn::NetworkDegeneracySources()) entries.push_back(e);
  return entries;
}

Status LoadOracleLabels(Options& options) {
  if (options.doa != "oracle" || options.labels_path.empty()) return Status::Ok();
  Result<std::vector<sim::LabelRow>> rows = sim::ReadLabelsCsv(options.labels_path);
  if (!rows.ok()) return rows.error();
  std::vector<slam::DegeneracyLabel> labels;
  labels.reserve(rows->size());
  for (const sim::LabelRow& row : *rows) {
    labels.push_back({row.stamp_ns, row.degenerate, row.eigen_ratio});
  }
  options.source_options.oracle_labels = std::move(labels);
  return Status::Ok();
}

}  // namespace doa::offline
