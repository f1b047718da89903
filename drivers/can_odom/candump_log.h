// can-utils `candump -l` log lines, one frame a line:
//   (1700000000.123456) can0 311#000003E8000003F2
// stamp in seconds with microseconds, interface, id as 3 hex digits (standard) or 8 (extended),
// `#`, 0..8 data bytes as hex, optionally a direction ` R`/` T` as asc2log writes. The replay
// folder's odom.candump uses it (docs/replay-format.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.h"
#include "drivers/can_odom/can_frame.h"

namespace doa::can_odom {

// Longest line the writer produces: "(" 20 digits "." 6 ")" " " iface(≤15) " " 8 "#" 16.
inline constexpr std::size_t kMaxCandumpLineChars = 80;

// Writes the line (no newline) into `out` and returns its length, or 0 when the frame cannot be
// written (negative stamp, dlc > 8, id out of range, interface empty or longer than 15 chars or
// containing whitespace) or `out` is too small. Stamps are written in whole microseconds,
// rounded down, as candump does. Never allocates.
std::size_t FormatCandumpLine(const CanFrame& frame, std::string_view interface_name,
                              std::span<char> out);
// Same, as a string; empty when the frame cannot be written.
std::string FormatCandumpLine(const CanFrame& frame, std::string_view interface_name);

enum class LineKind : std::uint8_t {
  kFrame,        // a classic data frame: `frame` is set
  kBlank,        // empty or a `#` comment line: nothing to do
  kUnsupported,  // well-formed but not a classic data frame (RTR `R`, CAN FD `##`, len8 `_`)
};

struct ParsedLine {
  LineKind kind = LineKind::kBlank;
  CanFrame frame;
  std::string_view interface_name;  // points into the parsed line
};

// Parses one line (without its newline). The error message says what is wrong with which
// field but not where: the readers below prefix `source:line:`.
Result<ParsedLine> ParseCandumpLine(std::string_view line);

struct CandumpReadOptions {
  // false: the first malformed line is an error naming the file and line number.
  // true: malformed lines are skipped and counted in bad_lines.
  bool skip_bad_lines = false;
};

struct CandumpLog {
  std::vector<CanFrame> frames;
  std::uint64_t bad_lines = 0;          // malformed lines skipped (skip_bad_lines only)
  std::uint64_t unsupported_lines = 0;  // RTR / CAN FD lines, always skipped
};

Result<CandumpLog> ParseCandumpLog(std::string_view text, std::string_view source_name,
                                   const CandumpReadOptions& options = {});
Result<CandumpLog> ReadCandumpFile(const std::string& path, const CandumpReadOptions& options = {});

std::string FormatCandumpLog(std::span<const CanFrame> frames, std::string_view interface_name);
// Writes the log atomically (temp file + rename). A frame that cannot be written is an error
// naming its index.
Status WriteCandumpFile(const std::string& path, std::span<const CanFrame> frames,
                        std::string_view interface_name = "can0");

// Streams a candump file one frame at a time (for the replay frame source and long logs).
class CandumpFileReader {
 public:
  static Result<CandumpFileReader> Open(const std::string& path,
                                        const CandumpReadOptions& options = {});

  // Next frame; kEndOfStream → an empty optional. A malformed line is an error `path:line: ...`
  // unless skip_bad_lines.
  Result<std::optional<CanFrame>> Next();

  std::uint64_t line_number() const { return line_number_; }
  std::uint64_t bad_lines() const { return bad_lines_; }
  std::uint64_t unsupported_lines() const { return unsupported_lines_; }
  const std::string& path() const { return path_; }

 private:
  CandumpFileReader(std::string path, const CandumpReadOptions& options, std::ifstream file);

  std::string path_;
  CandumpReadOptions options_;
  std::ifstream file_;
  std::string line_;
  std::uint64_t line_number_ = 0;
  std::uint64_t bad_lines_ = 0;
  std::uint64_t unsupported_lines_ = 0;
};

}  // namespace doa::can_odom
