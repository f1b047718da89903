#include "drivers/m10p/m10p_index.h"

#include <charconv>
#include <fstream>
#include <sstream>

#include "common/atomic_file.h"

namespace doa::m10p {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

template <class T>
bool ParseInteger(std::string_view text, T* value) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return ec == std::errc() && end == text.data() + text.size();
}

}  // namespace

std::string FormatM10pIndex(std::span<const PacketRecord> records) {
  std::string text = "# offset_bytes stamp_ns\n";
  text.reserve(text.size() + records.size() * 24);
  for (const PacketRecord& record : records) {
    text += std::to_string(record.offset_bytes);
    text += ' ';
    text += std::to_string(record.stamp_ns);
    text += '\n';
  }
  return text;
}

Status WriteM10pIndexFile(const std::string& path, std::span<const PacketRecord> records) {
  return WriteFileAtomically(path, FormatM10pIndex(records));
}

Result<std::vector<PacketRecord>> ParseM10pIndex(std::string_view text,
                                                 std::string_view source_name) {
  std::vector<PacketRecord> records;
  std::size_t line_number = 0;
  auto fail = [&](const std::string& what) {
    return Error{std::string(source_name) + ":" + std::to_string(line_number) + ": " + what};
  };
  while (!text.empty()) {
    const std::size_t newline = text.find('\n');
    const std::string_view line = Trim(text.substr(0, newline));
    text.remove_prefix(newline == std::string_view::npos ? text.size() : newline + 1);
    ++line_number;
    if (line.empty() || line.front() == '#') continue;
    const std::size_t space = line.find_first_of(" \t");
    if (space == std::string_view::npos) return fail("expected `offset_bytes stamp_ns`");
    PacketRecord record;
    if (!ParseInteger(line.substr(0, space), &record.offset_bytes)) {
      return fail("bad offset_bytes `" + std::string(line.substr(0, space)) + "`");
    }
    const std::string_view stamp_text = Trim(line.substr(space + 1));
    if (!ParseInteger(stamp_text, &record.stamp_ns)) {
      return fail("bad stamp_ns `" + std::string(stamp_text) + "`");
    }
    if (!records.empty() && record.offset_bytes <= records.back().offset_bytes) {
      return fail("offset_bytes " + std::to_string(record.offset_bytes) +
                  " does not increase (previous " + std::to_string(records.back().offset_bytes) +
                  ")");
    }
    if (!records.empty() && record.stamp_ns < records.back().stamp_ns) {
      return fail("stamp_ns " + std::to_string(record.stamp_ns) + " decreases (previous " +
                  std::to_string(records.back().stamp_ns) + ")");
    }
    records.push_back(record);
  }
  return records;
}

Result<std::vector<PacketRecord>> ReadM10pIndexFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return Error{"cannot open M10P index " + path};
  std::stringstream buffer;
  buffer << file.rdbuf();
  return ParseM10pIndex(buffer.str(), path);
}

}  // namespace doa::m10p
