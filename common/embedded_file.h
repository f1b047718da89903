// A file compiled into the binary (cmake/DoaEmbed.cmake): the live view's schemas and its
// status page travel inside doa-slamd, so nothing has to be installed beside it.
#pragma once

#include <span>
#include <string_view>

namespace doa {

struct EmbeddedFile {
  std::string_view name;  // the file's name without its folder, e.g. "index.html"
  std::string_view data;
};

// The file of that name in `files`, or nullptr.
inline const EmbeddedFile* FindEmbeddedFile(std::span<const EmbeddedFile> files,
                                            std::string_view name) {
  for (const EmbeddedFile& file : files) {
    if (file.name == name) return &file;
  }
  return nullptr;
}

}  // namespace doa
