#include "common/command_line.h"

#include <cstdio>
#include <string>

namespace doa::cli {

std::optional<int> Parse(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(app.help("", CLI::AppFormatMode::All).c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    const std::string name = app.get_name();
    std::fprintf(stderr, "%s: %s\nrun '%s --help' for the options\n", name.c_str(), e.what(),
                 name.c_str());
    return 2;
  }
  return std::nullopt;
}

}  // namespace doa::cli
