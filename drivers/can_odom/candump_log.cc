#include "drivers/can_odom/candump_log.h"

#include <charconv>
#include <cstdio>
#include <sstream>
#include <utility>

#include "common/atomic_file.h"

namespace doa::can_odom {
namespace {

constexpr std::size_t kMaxInterfaceChars = 15;  // IFNAMSIZ - 1
constexpr char kHexDigits[] = "0123456789ABCDEF";

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsSpace(s.back())) s.remove_suffix(1);
  return s;
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool IsValidInterfaceName(std::string_view name) {
  if (name.empty() || name.size() > kMaxInterfaceChars) return false;
  for (char c : name) {
    if (IsSpace(c) || c == '#' || c == '(' || c == ')') return false;
  }
  return true;
}

// Appends `digits` hex digits of `value` (most significant first).
char* PutHex(std::uint32_t value, int digits, char* out) {
  for (int i = digits - 1; i >= 0; --i) {
    *out++ = kHexDigits[(value >> (4 * i)) & 0xF];
  }
  return out;
}

std::string Quote(std::string_view s) { return "`" + std::string(s) + "`"; }

// "(sec.usec)": seconds and 1..9 fractional digits, scaled to ns.
Result<std::int64_t> ParseStamp(std::string_view token) {
  if (token.size() < 3 || token.front() != '(' || token.back() != ')') {
    return Error{"expected a `(seconds.micros)` stamp, got " + Quote(token)};
  }
  const std::string_view inner = token.substr(1, token.size() - 2);
  const std::size_t dot = inner.find('.');
  const std::string_view sec_text = inner.substr(0, dot);
  const std::string_view frac_text =
      dot == std::string_view::npos ? std::string_view{} : inner.substr(dot + 1);
  if (sec_text.empty() || sec_text.size() > 11 || frac_text.size() > 9 ||
      (dot != std::string_view::npos && frac_text.empty())) {
    return Error{"bad stamp " + Quote(token)};
  }
  std::int64_t seconds = 0;
  std::int64_t fraction = 0;
  for (char c : sec_text) {
    if (c < '0' || c > '9') return Error{"bad stamp " + Quote(token)};
    seconds = seconds * 10 + (c - '0');
  }
  for (char c : frac_text) {
    if (c < '0' || c > '9') return Error{"bad stamp " + Quote(token)};
    fraction = fraction * 10 + (c - '0');
  }
  for (std::size_t i = frac_text.size(); i < 9; ++i) fraction *= 10;
  // Keeps seconds · 1e9 inside int64 (year 2255).
  if (seconds > 9'000'000'000) return Error{"stamp out of range " + Quote(token)};
  return seconds * 1'000'000'000 + fraction;
}

}  // namespace

std::size_t FormatCandumpLine(const CanFrame& frame, std::string_view interface_name,
                              std::span<char> out) {
  const std::uint32_t max_id = frame.extended_id ? kMaxExtendedId : kMaxStandardId;
  if (frame.stamp_ns < 0 || frame.dlc > 8 || frame.id > max_id ||
      !IsValidInterfaceName(interface_name)) {
    return 0;
  }
  char buffer[kMaxCandumpLineChars + 8];
  const std::int64_t micros = frame.stamp_ns / 1000;
  const int prefix = std::snprintf(buffer, sizeof buffer, "(%lld.%06lld) ",
                                   static_cast<long long>(micros / 1'000'000),
                                   static_cast<long long>(micros % 1'000'000));
  if (prefix <= 0) return 0;
  char* p = buffer + prefix;
  for (char c : interface_name) *p++ = c;
  *p++ = ' ';
  p = PutHex(frame.id, frame.extended_id ? 8 : 3, p);
  *p++ = '#';
  for (std::size_t i = 0; i < frame.dlc; ++i) p = PutHex(frame.data[i], 2, p);
  const auto length = static_cast<std::size_t>(p - buffer);
  if (length > out.size()) return 0;
  std::copy(buffer, p, out.begin());
  return length;
}

std::string FormatCandumpLine(const CanFrame& frame, std::string_view interface_name) {
  char buffer[kMaxCandumpLineChars];
  const std::size_t length = FormatCandumpLine(frame, interface_name, buffer);
  return std::string(buffer, length);
}

Result<ParsedLine> ParseCandumpLine(std::string_view line) {
  line = Trim(line);
  ParsedLine parsed;
  if (line.empty() || line.front() == '#') return parsed;

  // Three whitespace-separated tokens: stamp, interface, frame.
  std::string_view tokens[3];
  std::string_view rest = line;
  for (std::string_view& token : tokens) {
    rest = Trim(rest);
    std::size_t end = 0;
    while (end < rest.size() && !IsSpace(rest[end])) ++end;
    token = rest.substr(0, end);
    rest.remove_prefix(end);
  }
  if (tokens[2].empty()) {
    return Error{"expected `(sec.usec) interface ID#DATA`, got " + Quote(line)};
  }
  // can-utils' asc2log (and candump -x) append the direction, R (received) or T (sent).
  const std::string_view trailing = Trim(rest);
  if (!trailing.empty() && trailing != "R" && trailing != "T") {
    return Error{"unexpected text after the frame: " + Quote(trailing)};
  }

  Result<std::int64_t> stamp = ParseStamp(tokens[0]);
  if (!stamp.ok()) return stamp.error();
  if (!IsValidInterfaceName(tokens[1])) return Error{"bad interface name " + Quote(tokens[1])};

  const std::string_view body = tokens[2];
  const std::size_t hash = body.find('#');
  if (hash == std::string_view::npos) return Error{"frame " + Quote(body) + " has no `#`"};
  const std::string_view id_text = body.substr(0, hash);
  std::string_view data_text = body.substr(hash + 1);

  CanFrame& frame = parsed.frame;
  if (id_text.size() == 3) {
    frame.extended_id = false;
  } else if (id_text.size() == 8) {
    frame.extended_id = true;
  } else {
    return Error{"bad CAN id " + Quote(id_text) + " (expected 3 or 8 hex digits)"};
  }
  std::uint32_t id = 0;
  for (char c : id_text) {
    const int v = HexValue(c);
    if (v < 0) return Error{"bad CAN id " + Quote(id_text) + " (not hex)"};
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  if (id > (frame.extended_id ? kMaxExtendedId : kMaxStandardId)) {
    return Error{"CAN id " + Quote(id_text) + " out of range"};
  }
  frame.id = id;
  frame.stamp_ns = *stamp;
  parsed.interface_name = tokens[1];

  if (!data_text.empty() &&
      (data_text.front() == 'R' || data_text.front() == 'r' || data_text.front() == '#')) {
    parsed.kind = LineKind::kUnsupported;  // remote request or CAN FD
    return parsed;
  }
  if (data_text.find('_') != std::string_view::npos) {
    parsed.kind = LineKind::kUnsupported;  // classic frame with a raw DLC above 8
    return parsed;
  }
  if (data_text.size() % 2 != 0 || data_text.size() > 16) {
    return Error{"bad data " + Quote(data_text) + " (expected 0..8 bytes as hex pairs)"};
  }
  frame.dlc = static_cast<std::uint8_t>(data_text.size() / 2);
  for (std::size_t i = 0; i < frame.dlc; ++i) {
    const int hi = HexValue(data_text[2 * i]);
    const int lo = HexValue(data_text[2 * i + 1]);
    if (hi < 0 || lo < 0) return Error{"bad data " + Quote(data_text) + " (not hex)"};
    frame.data[i] = static_cast<std::uint8_t>((hi << 4) | lo);
  }
  parsed.kind = LineKind::kFrame;
  return parsed;
}

Result<CandumpLog> ParseCandumpLog(std::string_view text, std::string_view source_name,
                                   const CandumpReadOptions& options) {
  CandumpLog log;
  std::uint64_t line_number = 0;
  while (!text.empty()) {
    const std::size_t newline = text.find('\n');
    const std::string_view line = text.substr(0, newline);
    text.remove_prefix(newline == std::string_view::npos ? text.size() : newline + 1);
    ++line_number;
    Result<ParsedLine> parsed = ParseCandumpLine(line);
    if (!parsed.ok()) {
      if (options.skip_bad_lines) {
        ++log.bad_lines;
        continue;
      }
      return Error{std::string(source_name) + ":" + std::to_string(line_number) + ": " +
                   parsed.error().message};
    }
    if (parsed->kind == LineKind::kFrame) log.frames.push_back(parsed->frame);
    if (parsed->kind == LineKind::kUnsupported) ++log.unsupported_lines;
  }
  return log;
}

Result<CandumpLog> ReadCandumpFile(const std::string& path, const CandumpReadOptions& options) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return Error{"cannot open candump log " + path};
  std::stringstream buffer;
  buffer << file.rdbuf();
  return ParseCandumpLog(buffer.str(), path, options);
}

std::string FormatCandumpLog(std::span<const CanFrame> frames, std::string_view interface_name) {
  std::string text;
  text.reserve(frames.size() * 44);
  char line[kMaxCandumpLineChars];
  for (const CanFrame& frame : frames) {
    const std::size_t length = FormatCandumpLine(frame, interface_name, line);
    if (length == 0) return {};
    text.append(line, length);
    text += '\n';
  }
  return text;
}

Status WriteCandumpFile(const std::string& path, std::span<const CanFrame> frames,
                        std::string_view interface_name) {
  std::string text;
  text.reserve(frames.size() * 44);
  char line[kMaxCandumpLineChars];
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::size_t length = FormatCandumpLine(frames[i], interface_name, line);
    if (length == 0) {
      return Error{"cannot write frame " + std::to_string(i) + " to " + path +
                   ": negative stamp, dlc > 8, id out of range or bad interface name"};
    }
    text.append(line, length);
    text += '\n';
  }
  return WriteFileAtomically(path, text);
}

CandumpFileReader::CandumpFileReader(std::string path, const CandumpReadOptions& options,
                                     std::ifstream file)
    : path_(std::move(path)), options_(options), file_(std::move(file)) {}

Result<CandumpFileReader> CandumpFileReader::Open(const std::string& path,
                                                  const CandumpReadOptions& options) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return Error{"cannot open candump log " + path};
  return CandumpFileReader(path, options, std::move(file));
}

Result<std::optional<CanFrame>> CandumpFileReader::Next() {
  while (std::getline(file_, line_)) {
    ++line_number_;
    Result<ParsedLine> parsed = ParseCandumpLine(line_);
    if (!parsed.ok()) {
      if (options_.skip_bad_lines) {
        ++bad_lines_;
        continue;
      }
      return Error{path_ + ":" + std::to_string(line_number_) + ": " + parsed.error().message};
    }
    if (parsed->kind == LineKind::kUnsupported) ++unsupported_lines_;
    if (parsed->kind == LineKind::kFrame) return std::optional<CanFrame>(parsed->frame);
  }
  if (file_.bad()) return Error{path_ + ": read error after line " + std::to_string(line_number_)};
  return std::optional<CanFrame>();
}

}  // namespace doa::can_odom
