#include "daemon/config_table.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace doa::daemon {

ConfigTable::ConfigTable(const toml::table* table, std::string path, std::string source)
    : table_(table), path_(std::move(path)), source_(std::move(source)) {}

std::string ConfigTable::Name(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

std::string ConfigTable::Where(const toml::node* node) const {
  if (node == nullptr || node->source().begin.line == 0) return source_;
  return fmt::format("{}:{}", source_, node->source().begin.line);
}

void ConfigTable::SetError(std::string message) {
  if (!error_) error_ = Error{std::move(message)};
}

void ConfigTable::Fail(std::string_view key, const std::string& message) {
  const toml::node* node = table_ != nullptr ? table_->get(key) : nullptr;
  SetError(fmt::format("{}: {}: {}", Where(node), Name(key), message));
}

const toml::node* ConfigTable::Find(std::string_view key) {
  used_.emplace(key);
  return table_ != nullptr ? table_->get(key) : nullptr;
}

void ConfigTable::Bool(std::string_view key, bool& value) {
  const toml::node* node = Find(key);
  if (node == nullptr) return;
  if (const auto parsed = node->value_exact<bool>()) {
    value = *parsed;
  } else {
    SetError(fmt::format("{}: {}: expected true or false", Where(node), Name(key)));
  }
}

void ConfigTable::Int(std::string_view key, std::int64_t& value, std::int64_t min,
                      std::int64_t max) {
  const toml::node* node = Find(key);
  if (node == nullptr) return;
  const auto parsed = node->value_exact<std::int64_t>();
  if (!parsed) {
    SetError(fmt::format("{}: {}: expected an integer", Where(node), Name(key)));
  } else if (*parsed < min || *parsed > max) {
    SetError(fmt::format("{}: {} = {} is out of range [{}, {}]", Where(node), Name(key), *parsed,
                         min, max));
  } else {
    value = *parsed;
  }
}

void ConfigTable::Double(std::string_view key, double& value, double min, double max) {
  const toml::node* node = Find(key);
  if (node == nullptr) return;
  // An integer literal is fine for a real-valued key (`max_range_m = 25`).
  std::optional<double> parsed = node->value_exact<double>();
  if (!parsed) {
    if (const auto integer = node->value_exact<std::int64_t>()) {
      parsed = static_cast<double>(*integer);
    }
  }
  if (!parsed) {
    SetError(fmt::format("{}: {}: expected a number", Where(node), Name(key)));
  } else if (!std::isfinite(*parsed) || *parsed < min || *parsed > max) {
    SetError(fmt::format("{}: {} = {} is out of range [{}, {}]", Where(node), Name(key), *parsed,
                         min, max));
  } else {
    value = *parsed;
  }
}

void ConfigTable::Float(std::string_view key, float& value, double min, double max) {
  double wide = static_cast<double>(value);
  Double(key, wide, min, max);
  value = static_cast<float>(wide);
}

void ConfigTable::String(std::string_view key, std::string& value) {
  const toml::node* node = Find(key);
  if (node == nullptr) return;
  if (const auto parsed = node->value_exact<std::string>()) {
    value = *parsed;
  } else {
    SetError(fmt::format("{}: {}: expected a string", Where(node), Name(key)));
  }
}

void ConfigTable::Choice(std::string_view key, std::string& value,
                         std::initializer_list<std::string_view> choices) {
  std::string chosen = value;
  String(key, chosen);
  for (std::string_view choice : choices) {
    if (chosen == choice) {
      value = chosen;
      return;
    }
  }
  Fail(key, fmt::format("\"{}\" is not one of: {}", chosen, fmt::join(choices, ", ")));
}

ConfigTable ConfigTable::Table(std::string_view key) {
  const toml::node* node = Find(key);
  const toml::table* sub = node != nullptr ? node->as_table() : nullptr;
  if (node != nullptr && sub == nullptr) {
    SetError(fmt::format("{}: {}: expected a table", Where(node), Name(key)));
  }
  return ConfigTable(sub, Name(key), source_);
}

void ConfigTable::Adopt(const Status& status) {
  if (!status) SetError(status.error().message);
}

Status ConfigTable::Finish() {
  if (table_ != nullptr) {
    for (const auto& [key, node] : *table_) {
      if (used_.find(key.str()) != used_.end()) continue;
      const std::string where = key.source().begin.line != 0
                                    ? fmt::format("{}:{}", source_, key.source().begin.line)
                                    : Where(&node);
      SetError(fmt::format("{}: unknown key {}", where, Name(key.str())));
      break;
    }
  }
  if (error_) return *error_;
  return Status::Ok();
}

}  // namespace doa::daemon
