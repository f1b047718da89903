// Where the checkout is, for tools and tests that read committed files (scenarios, configs,
// golden data). One translation unit knows the path, so that every other object file is the
// same for any checkout location and ccache can share them between clones.
#pragma once

namespace doa {

// The source tree the build was configured from (CMAKE_SOURCE_DIR), without a trailing slash.
const char* SourceDirectory();

}  // namespace doa
