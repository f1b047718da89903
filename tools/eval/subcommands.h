// doa-eval's subcommands. Each lives in its own file, registers itself on doa-eval's command
// line (common/command_line.h) and is listed once in main.cc. What it runs returns the process
// exit code (0 ok, 1 failure, 2 bad usage); its last stdout line is its machine-readable summary.
#pragma once

#include "common/command_line.h"

namespace doa::eval {

// relations.cc: the Kümmerle et al. 2009 relations metric.
cli::Subcommand AddRelations(CLI::App& doa_eval);
// ate.cc: ATE (shared start and SE(2)-aligned) and RPE against ground truth (sim engineer).
cli::Subcommand AddAte(CLI::App& doa_eval);
// detection.cc: detection success ratio of a factor series against labels (sim engineer).
cli::Subcommand AddDetection(CLI::App& doa_eval);

}  // namespace doa::eval
