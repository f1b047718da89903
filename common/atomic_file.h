// Writes a file so that a crash never leaves it torn: write a temporary file beside it, fsync,
// rename over the target, fsync the directory.
#pragma once

#include <string>
#include <string_view>

#include "common/result.h"

namespace doa {

Status WriteFileAtomically(const std::string& path, std::string_view contents);

}  // namespace doa
