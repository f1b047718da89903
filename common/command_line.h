// The one command-line parser of every tool: CLI11 (Debian's libcli11-dev, header-only) with the
// project's conventions, so that every tool's --help and errors look alike:
//   --help / -h  prints the usage on stdout, exit code 0 (a subcommand's --help, its own);
//   a bad value, a missing value or an unknown flag prints "TOOL: what is wrong" and
//   "run 'TOOL --help' for the options" on stderr, exit code 2 (TOOL names the subcommand too:
//   "doa-sim run").
// Parse() also makes every option follow the same rules, whatever the tool:
//   - numbers are whole decimal strings: an integer option takes [-]digits (no sign for an
//     unsigned one; 010 is ten, 0x10 an error), a real option a finite decimal number (no inf,
//     nan or hex), both checked before any ->check(CLI::Range(lo, hi)). This keys on CLI11's
//     type names INT, UINT and FLOAT: give a number option no other ->type_name();
//   - an option given twice keeps its last value (a recipe's flags, then the command line's).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace doa::cli {

inline constexpr int kExitUsage = 2;

// Parses argv into `app`. Returns the exit code when the tool must stop now (help or error),
// nothing when it should go on.
std::optional<int> Parse(CLI::App& app, int argc, const char* const* argv);
// The same for arguments without the program's name (a tool that expands some first).
std::optional<int> Parse(CLI::App& app, const std::vector<std::string>& args);

// Parses with the same rules without printing: nothing when it worked, else CLI11's message
// (which names the flag). For a library function that returns its errors (--help is one here).
std::optional<std::string> TryParse(CLI::App& app, const std::vector<std::string>& args);

// For what only the tool can check after parsing: prints "TOOL: message" and the --help hint
// (TOOL with its subcommand's name when `app` is one) and returns kExitUsage.
int UsageError(const CLI::App& app, std::string_view message);

// "doa-eval ate": the app's name after its parents'.
std::string FullName(const CLI::App& app);

// The help starts with these forms ("Usage: FIRST", "  or:  SECOND", ...) instead of CLI11's
// one "Usage: TOOL [OPTIONS]" line: the shape help2man turns into a SYNOPSIS. Without it the
// help still starts with CLI11's usage line, then the description.
void SetUsage(CLI::App& app, std::vector<std::string> forms);

// A tool of subcommands: each registers its CLI::App and what it runs once parsed.
struct Subcommand {
  CLI::App* app = nullptr;
  std::function<int()> run;
};
// Runs the subcommand that was given (the app requires one: require_subcommand(1)).
int RunGiven(const std::vector<Subcommand>& subcommands);

}  // namespace doa::cli
