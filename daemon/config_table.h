// Reads one TOML table of the daemon's configuration, Cartographer-options style: every key is
// fetched with its type and range, defaults apply when it is absent, and whatever key was not
// fetched is rejected with its name and line. The first error wins and names key and line.
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <set>
#include <string>
#include <string_view>

#include "common/result.h"

namespace doa::daemon {

class ConfigTable {
 public:
  // table may be null (the table is absent: every key takes its default). `path` is the dotted
  // name used in messages ("lidar", "realtime.slam"), `source` the file name.
  ConfigTable(const toml::table* table, std::string path, std::string source);

  void Bool(std::string_view key, bool& value);
  void Int(std::string_view key, std::int64_t& value, std::int64_t min, std::int64_t max);
  void Double(std::string_view key, double& value, double min, double max);
  void Float(std::string_view key, float& value, double min, double max);
  void String(std::string_view key, std::string& value);
  // A string that must be one of `choices`.
  void Choice(std::string_view key, std::string& value,
              std::initializer_list<std::string_view> choices);
  // A sub-table (absent -> every key of it takes its default).
  ConfigTable Table(std::string_view key);

  // Marks a key as handled elsewhere (not reported as unknown).
  void Skip(std::string_view key) { used_.emplace(key); }
  // Records an error found by the caller (a cross-key check), naming this table's key.
  void Fail(std::string_view key, const std::string& message);
  // Keeps a sub-table's error (from its Finish) as this table's, unless one came first.
  void Adopt(const Status& status);
  // Unknown keys become errors; returns the first error recorded in this table.
  Status Finish();
  bool ok() const { return !error_.has_value(); }

 private:
  const toml::node* Find(std::string_view key);
  std::string Where(const toml::node* node) const;  // "FILE:LINE"
  std::string Name(std::string_view key) const;     // "table.key"
  void SetError(std::string message);

  const toml::table* table_;
  std::string path_;
  std::string source_;
  std::set<std::string, std::less<>> used_;
  std::optional<Error> error_;
};

}  // namespace doa::daemon
