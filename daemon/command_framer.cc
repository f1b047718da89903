#include "daemon/command_framer.h"

namespace doa::daemon {

void CommandFramer::Feed(std::string_view bytes) {
  if (!idle()) return;  // the caller broke the contract: drop rather than grow
  unread_.assign(bytes);
  unread_at_ = 0;
}

CommandFramer::Next CommandFramer::Take(std::string& line) {
  while (unread_at_ < unread_.size()) {
    const std::string_view rest = std::string_view(unread_).substr(unread_at_);
    const std::size_t newline = rest.find('\n');
    const std::string_view piece = rest.substr(0, newline);
    unread_at_ += newline == std::string_view::npos ? rest.size() : newline + 1;
    if (discarding_) {
      if (newline != std::string_view::npos) discarding_ = false;
      continue;
    }
    if (partial_.size() + piece.size() > kMaxCommandBytes) {
      partial_.clear();
      discarding_ = newline == std::string_view::npos;
      return Next::kTooLong;
    }
    partial_.append(piece);
    if (newline == std::string_view::npos) break;
    line.assign(partial_);
    partial_.clear();
    return Next::kLine;
  }
  return Next::kNone;
}

}  // namespace doa::daemon
