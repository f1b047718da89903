// doa-eval SUBCOMMAND [options]: evaluation tools. Add a subcommand with one line here.
#include "common/command_line.h"
#include "tools/eval/subcommands.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Evaluation of trajectories and degeneracy factors (SUBCOMMAND --help for its "
      "options).",
      "doa-eval"};
  app.require_subcommand(1);
  const std::vector<doa::cli::Subcommand> subcommands = {
      doa::eval::AddRelations(app),
      doa::eval::AddAte(app),
      doa::eval::AddDetection(app),
  };
  if (std::optional<int> code = doa::cli::Parse(app, argc, argv)) return *code;
  return doa::cli::RunGiven(subcommands);
}
