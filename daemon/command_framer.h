// Splits a client's byte stream into command lines with hard bounds: no line longer than
// kMaxCommandBytes is ever kept (the rest of an over-long line is discarded up to its newline
// and reported once), and bytes are taken in only once the previous ones are all framed, so a
// client holds at most one read chunk plus one partial line of the daemon's memory whatever it
// sends. Pure: the control server feeds it what recv() returned; the fuzzer feeds it anything.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "daemon/control_protocol.h"

namespace doa::daemon {

class CommandFramer {
 public:
  enum class Next : std::uint8_t {
    kLine,     // `line` holds a complete command line (without '\n')
    kTooLong,  // a line exceeded kMaxCommandBytes; it is skipped up to its newline
    kNone,     // everything fed so far is framed (a partial line may be kept)
  };

  // Only when idle(): takes a copy of received bytes.
  void Feed(std::string_view bytes);
  Next Take(std::string& line);
  // Nothing fed is waiting to be framed: Feed may be called.
  bool idle() const { return unread_at_ == unread_.size(); }
  std::size_t buffered_bytes() const { return unread_.size() - unread_at_ + partial_.size(); }

 private:
  std::string unread_;
  std::size_t unread_at_ = 0;
  std::string partial_;  // at most kMaxCommandBytes
  bool discarding_ = false;
};

}  // namespace doa::daemon
