// The --doa table. A module that provides a source appends one entry here
// (name, factory, needs_hessian) and links its library to doa-offline.
#include "tools/offline/offline_options.h"

namespace doa::offline {

std::vector<slam::DegeneracySourceEntry> DegeneracySources() {
  std::vector<slam::DegeneracySourceEntry> entries = slam::BuiltinDegeneracySources();
  return entries;
}

}  // namespace doa::offline
