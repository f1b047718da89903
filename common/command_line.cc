#include "common/command_line.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <system_error>

namespace doa::cli {
namespace {

// Usage first (the given forms, or CLI11's line), then the description, options, subcommands
// and footer: what help2man expects of a --help.
class Formatter final : public CLI::Formatter {
 public:
  explicit Formatter(std::vector<std::string> forms = {}) : forms_(std::move(forms)) {}

  std::string make_help(const CLI::App* app, std::string name,
                        CLI::AppFormatMode mode) const override {
    if (mode == CLI::AppFormatMode::Sub) return make_expanded(app);
    std::string out;
    if (forms_.empty()) {
      out = make_usage(app, name);
    } else {
      for (std::size_t i = 0; i < forms_.size(); ++i) {
        out += (i == 0 ? "Usage: " : "  or:  ") + forms_[i] + "\n";
      }
    }
    const std::string description = make_description(app);
    if (!description.empty()) out += "\n" + description;
    out += make_positionals(app);
    out += make_groups(app, mode);
    out += make_subcommands(app, mode);
    out += "\n" + make_footer(app);
    return out;
  }

 private:
  std::vector<std::string> forms_;
};

// [-]digits, read as decimal: CLI11 converts integers with base 0 (010 would be 8, 0x10 16) and
// wraps a negative number into an unsigned one; this runs before it (and before any range
// check), drops leading zeros, and refuses the rest.
std::string CheckInteger(std::string& text, bool is_signed) {
  const bool negative = is_signed && !text.empty() && text.front() == '-';
  std::string_view digits(text);
  if (negative) digits.remove_prefix(1);
  const bool decimal = !digits.empty() && std::all_of(digits.begin(), digits.end(),
                                                      [](char c) { return c >= '0' && c <= '9'; });
  if (decimal) {
    while (digits.size() > 1 && digits.front() == '0') digits.remove_prefix(1);
    const std::string normal = (negative ? "-" : "") + std::string(digits);
    // CLI11 refuses a value outside a narrower type; here what 64 bits cannot hold.
    const char* end = normal.data() + normal.size();
    std::int64_t signed_value = 0;
    std::uint64_t unsigned_value = 0;
    const std::errc error = is_signed ? std::from_chars(normal.data(), end, signed_value).ec
                                      : std::from_chars(normal.data(), end, unsigned_value).ec;
    if (error == std::errc()) {
      text = normal;
      return {};
    }
  }
  return std::string(is_signed ? "expected an integer" : "expected a non-negative integer") +
         " (decimal digits), got '" + text + "'";
}

// A finite decimal number, rewritten as the exact hexadecimal form of the nearest double: CLI11
// converts through long double, which could round a decimal twice.
std::string CheckReal(std::string& text) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  if (error != std::errc() || stop != end || !std::isfinite(value)) {
    return "expected a finite number, got '" + text + "'";
  }
  char hex[64];
  const auto written =
      std::to_chars(hex, hex + sizeof hex, std::abs(value), std::chars_format::hex);
  text = std::string(std::signbit(value) ? "-0x" : "0x") + std::string(hex, written.ptr);
  return {};
}

void Prepare(CLI::App& app) {
  if (!std::dynamic_pointer_cast<Formatter>(app.get_formatter())) {
    app.formatter(std::make_shared<Formatter>());
  }
  for (CLI::Option* option : app.get_options()) {
    if (option->get_items_expected_max() <= 1 &&
        option->get_multi_option_policy() == CLI::MultiOptionPolicy::Throw) {
      option->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    }
    // The type name, without what validators append (":INT in [0 - 9]").
    const std::string full_type = option->get_type_name();
    const std::string type = full_type.substr(0, full_type.find(':'));
    if (type == "INT" || type == "UINT") {
      const bool is_signed = type == "INT";
      option->transform(CLI::Validator(
          [is_signed](std::string& text) { return CheckInteger(text, is_signed); }, "", ""));
    } else if (type == "FLOAT") {
      option->transform(CLI::Validator(CheckReal, "", ""));
    }
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) Prepare(*sub);
}

// The subcommand the parser reached (the app itself when none).
const CLI::App& Deepest(const CLI::App& app) {
  const CLI::App* current = &app;
  for (std::vector<CLI::App*> given = current->get_subcommands(); !given.empty();
       given = current->get_subcommands()) {
    current = given.front();
  }
  return *current;
}

// What to say of a failed parse. CLI11 checks required options and subcommands before it
// reports the arguments it did not know, so "--out is required" would hide a mistyped flag:
// an unknown argument is named first.
std::string Explain(const CLI::App& app, const CLI::ParseError& error) {
  const std::vector<std::string> unknown = app.remaining(true);
  if (unknown.empty() || dynamic_cast<const CLI::ExtrasError*>(&error) != nullptr) {
    return error.what();
  }
  std::string text = unknown.size() == 1 ? "unknown argument " : "unknown arguments ";
  for (std::size_t i = 0; i < unknown.size(); ++i) text += (i == 0 ? "" : " ") + unknown[i];
  return text;
}

template <class ParseFn>
std::optional<int> ParseWith(CLI::App& app, ParseFn parse) {
  Prepare(app);
  try {
    parse();
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(app.help("", CLI::AppFormatMode::All).c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    return UsageError(Deepest(app), Explain(app, e));
  }
  return std::nullopt;
}

}  // namespace

std::optional<int> Parse(CLI::App& app, int argc, const char* const* argv) {
  return ParseWith(app, [&] { app.parse(argc, argv); });
}

std::optional<int> Parse(CLI::App& app, const std::vector<std::string>& args) {
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 pops from the back
  return ParseWith(app, [&] { app.parse(reversed); });
}

std::optional<std::string> TryParse(CLI::App& app, const std::vector<std::string>& args) {
  Prepare(app);
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    return std::string("--help is not an option here");
  } catch (const CLI::ParseError& e) {
    return Explain(app, e);
  }
  return std::nullopt;
}

std::string FullName(const CLI::App& app) {
  std::string name = app.get_name();
  for (const CLI::App* parent = app.get_parent(); parent != nullptr;
       parent = parent->get_parent()) {
    name = parent->get_name() + " " + name;
  }
  return name;
}

int UsageError(const CLI::App& app, std::string_view message) {
  const std::string name = FullName(app);
  std::fprintf(stderr, "%s: %.*s\nrun '%s --help' for the options\n", name.c_str(),
               static_cast<int>(message.size()), message.data(), name.c_str());
  return kExitUsage;
}

void SetUsage(CLI::App& app, std::vector<std::string> forms) {
  app.formatter(std::make_shared<Formatter>(std::move(forms)));
}

int RunGiven(const std::vector<Subcommand>& subcommands) {
  for (const Subcommand& subcommand : subcommands) {
    if (subcommand.app->parsed()) return subcommand.run();
  }
  return kExitUsage;  // unreachable with require_subcommand(1)
}

}  // namespace doa::cli
