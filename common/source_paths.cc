#include "common/source_paths.h"

namespace doa {

const char* SourceDirectory() { return DOA_SOURCE_DIR_PATH; }

}  // namespace doa
