// doa-eval SUBCOMMAND [options]: evaluation tools. Add a subcommand with one table entry.
#include <cstdio>
#include <cstring>

#include "tools/eval/subcommands.h"

namespace {

struct Subcommand {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);
};

constexpr Subcommand kSubcommands[] = {
    {"relations", "relations metric (Kümmerle et al. 2009) of a TUM trajectory",
     doa::eval::RunRelations},
    {"ate", "absolute trajectory error (shared start and SE(2)-aligned) and RPE",
     doa::eval::RunAte},
    {"detection", "degeneracy detection success ratio of factor.csv against labels.csv",
     doa::eval::RunDetection},
};

int Usage(std::FILE* out) {
  std::fputs("usage: doa-eval SUBCOMMAND [options]   (SUBCOMMAND --help for its options)\n", out);
  for (const Subcommand& s : kSubcommands) std::fprintf(out, "  %-12s %s\n", s.name, s.summary);
  return out == stdout ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return Usage(stderr);
  if (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) return Usage(stdout);
  for (const Subcommand& s : kSubcommands) {
    if (std::strcmp(argv[1], s.name) == 0) return s.run(argc - 2, argv + 2);
  }
  std::fprintf(stderr, "doa-eval: unknown subcommand '%s'\n", argv[1]);
  return Usage(stderr);
}
