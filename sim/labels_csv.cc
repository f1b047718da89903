#include "sim/labels_csv.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace doa::sim {

Result<std::int64_t> ParseSecondsToNs(const std::string& text) {
  const std::size_t dot = text.find('.');
  const std::string whole = text.substr(0, dot);
  const std::string fraction = dot == std::string::npos ? "" : text.substr(dot + 1);
  std::int64_t seconds = 0;
  const auto [ptr, ec] = std::from_chars(whole.data(), whole.data() + whole.size(), seconds);
  if (whole.empty() || ec != std::errc() || ptr != whole.data() + whole.size() || seconds < 0 ||
      seconds > 9'000'000'000LL) {
    return Error{"not a time in seconds: '" + text + "'"};
  }
  std::int64_t ns = 0;
  int digits = 0;
  for (const char c : fraction) {
    if (c < '0' || c > '9') return Error{"not a time in seconds: '" + text + "'"};
    if (digits < 9) {
      ns = ns * 10 + (c - '0');
      ++digits;
    }
  }
  for (; digits < 9; ++digits) ns *= 10;
  return seconds * 1'000'000'000LL + ns;
}

std::string FormatLabelsCsvRow(const LabelRow& row) {
  char text[96];
  std::snprintf(text, sizeof text, "%lld.%09lld,%d,%.6f",
                static_cast<long long>(row.stamp_ns / 1'000'000'000),
                static_cast<long long>(row.stamp_ns % 1'000'000'000), row.degenerate ? 1 : 0,
                row.eigen_ratio);
  return text;
}

Result<std::vector<LabelRow>> ParseLabelsCsv(const std::string& text, const std::string& source) {
  std::vector<LabelRow> rows;
  std::istringstream stream(text);
  std::string line;
  int line_number = 0;
  while (std::getline(stream, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (line_number == 1 && line.rfind("stamp_s", 0) == 0) continue;
    auto fail = [&](const std::string& what) {
      return Error{source + ":" + std::to_string(line_number) + ": " + what};
    };
    const std::size_t c1 = line.find(',');
    const std::size_t c2 = c1 == std::string::npos ? c1 : line.find(',', c1 + 1);
    if (c2 == std::string::npos) return fail("expected `stamp_s,degenerate,eigen_ratio`");
    auto stamp = ParseSecondsToNs(line.substr(0, c1));
    if (!stamp) return fail(stamp.error().message);
    const std::string flag = line.substr(c1 + 1, c2 - c1 - 1);
    if (flag != "0" && flag != "1") return fail("degenerate must be 0 or 1, got '" + flag + "'");
    const std::string ratio_text = line.substr(c2 + 1);
    double ratio = 0.0;
    const auto [ptr, ec] =
        std::from_chars(ratio_text.data(), ratio_text.data() + ratio_text.size(), ratio);
    if (ec != std::errc() || ptr != ratio_text.data() + ratio_text.size() ||
        !std::isfinite(ratio)) {
      return fail("eigen_ratio is not a number: '" + ratio_text + "'");
    }
    if (!rows.empty() && *stamp < rows.back().stamp_ns) return fail("stamp goes backwards");
    rows.push_back({*stamp, flag == "1", ratio});
  }
  return rows;
}

Result<std::vector<LabelRow>> ReadLabelsCsv(const std::string& path) {
  std::ifstream file(path);
  if (!file) return Error{"cannot open labels file " + path};
  std::stringstream buffer;
  buffer << file.rdbuf();
  return ParseLabelsCsv(buffer.str(), path);
}

}  // namespace doa::sim
