// The one command-line parser of every tool: CLI11 (Debian's libcli11-dev, header-only) with the
// project's conventions, so that every tool's --help and errors look alike:
//   --help / -h  prints the usage on stdout, exit code 0;
//   a bad value, a missing value or an unknown flag prints "TOOL: what is wrong" and
//   "run 'TOOL --help' for the options" on stderr, exit code 2.
// Numbers are checked by CLI11 (a whole number where an integer is asked for, no trailing
// text); ranges with ->check(CLI::Range(lo, hi)).
#pragma once

#include <CLI/CLI.hpp>
#include <optional>

namespace doa::cli {

// Parses argv into `app`. Returns the exit code when the tool must stop now (help or error),
// nothing when it should go on.
std::optional<int> Parse(CLI::App& app, int argc, const char* const* argv);

}  // namespace doa::cli
