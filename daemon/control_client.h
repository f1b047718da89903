// The client side of the control socket (doa-slamctl and the tests): connect, send one command
// line, read reply lines, each with a timeout so a wedged daemon cannot hang the caller.
#pragma once

#include <string>
#include <string_view>

#include "common/result.h"

namespace doa::daemon {

class ControlClient {
 public:
  static Result<ControlClient> Connect(const std::string& socket_path);
  ~ControlClient();
  ControlClient(ControlClient&& other) noexcept;
  ControlClient& operator=(ControlClient&&) = delete;
  ControlClient(const ControlClient&) = delete;
  ControlClient& operator=(const ControlClient&) = delete;

  Status Send(std::string_view command_line);
  // The next reply line without its newline; an error after timeout_ms or when the daemon
  // closed the connection.
  Result<std::string> ReadLine(int timeout_ms);
  // Send + ReadLine.
  Result<std::string> Request(std::string_view command_line, int timeout_ms);

 private:
  explicit ControlClient(int fd) : fd_(fd) {}
  int fd_;
  std::string buffer_;
};

}  // namespace doa::daemon
