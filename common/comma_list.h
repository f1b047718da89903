// Command-line lists such as "--scenarios a,b,c": the items between commas, empty ones dropped.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace doa {

std::vector<std::string> SplitCommaList(std::string_view text);

}  // namespace doa
