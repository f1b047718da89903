// doa-eval's subcommands. Each lives in its own file and is listed once in main.cc's table.
// A subcommand gets the arguments after its name and returns the process exit code
// (0 ok, 1 failure, 2 bad usage); its last stdout line is its machine-readable summary.
#pragma once

namespace doa::eval {

// relations.cc: the Kümmerle et al. 2009 relations metric.
int RunRelations(int argc, char** argv);
// ate.cc: ATE (shared start and SE(2)-aligned) and RPE against ground truth (sim engineer).
int RunAte(int argc, char** argv);
// detection.cc: detection success ratio of a factor series against labels (sim engineer).
int RunDetection(int argc, char** argv);

}  // namespace doa::eval
