#include "common/comma_list.h"

namespace doa {

std::vector<std::string> SplitCommaList(std::string_view text) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = text.find(',', begin);
    const std::string_view item =
        text.substr(begin, end == std::string_view::npos ? std::string_view::npos : end - begin);
    if (!item.empty()) out.emplace_back(item);
    if (end == std::string_view::npos) break;
    begin = end + 1;
  }
  return out;
}

}  // namespace doa
