// The --doa table. A module that provides a source appends one entry here
// (name, factory, needs_hessian) and links its library to doa-offline.
#include "nn/factor_source/network_source.h"
#include "tools/offline/offline_options.h"

namespace doa::offline {

std::vector<slam::DegeneracySourceEntry> DegeneracySources() {
  std::vector<slam::DegeneracySourceEntry> entries = slam::BuiltinDegeneracySources();
  for (slam::DegeneracySourceEntry& e : nn::NetworkDegeneracySources()) entries.push_back(e);
  return entries;
}

}  // namespace doa::offline
