// doa-eval relations --traj FILE.tum --relations FILE [--max-dt-s X] [--min-matched F]
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "common/command_line.h"
#include "common/tum_trajectory.h"
#include "tools/eval/relations_metric.h"
#include "tools/eval/subcommands.h"

namespace doa::eval {
namespace {

struct RelationsArgs {
  std::string traj_path;
  std::string relations_path;
  RelationsOptions options;
  double min_matched = 0.95;
};

int RunRelations(const RelationsArgs& args) {
  auto trajectory = ReadTumFile(args.traj_path);
  if (!trajectory.ok()) {
    std::fprintf(stderr, "doa-eval relations: %s\n", trajectory.error().message.c_str());
    return 1;
  }
  auto relations = ReadRelationsFile(args.relations_path);
  if (!relations.ok()) {
    std::fprintf(stderr, "doa-eval relations: %s\n", relations.error().message.c_str());
    return 1;
  }
  const RelationsResult r = EvaluateRelations(trajectory.value(), relations.value(), args.options);
  const std::size_t total = r.relations + r.unmatched;
  const double matched =
      total > 0 ? static_cast<double>(r.relations) / static_cast<double>(total) : 0.0;
  std::printf("trans_sq_mean_m2=%.6f rot_sq_mean_deg2=%.6f\n", r.trans_sq_mean_m2,
              r.rot_sq_mean_deg2);
  std::printf(
      "relations=%zu unmatched=%zu matched_fraction=%.4f trans_abs_mean_m=%.4f "
      "trans_abs_std_m=%.4f rot_abs_mean_deg=%.4f rot_abs_std_deg=%.4f\n",
      r.relations, r.unmatched, matched, r.trans_abs_mean_m, r.trans_abs_std_m, r.rot_abs_mean_deg,
      r.rot_abs_std_deg);
  if (total == 0 || matched < args.min_matched) {
    std::fprintf(stderr,
                 "doa-eval relations: only %zu of %zu relations matched a pose within %g s "
                 "(need %.0f %%): the figures above do not measure this trajectory\n",
                 r.relations, total, args.options.max_stamp_difference_s, 100.0 * args.min_matched);
    return 1;
  }
  return 0;
}

}  // namespace

cli::Subcommand AddRelations(CLI::App& doa_eval) {
  auto args = std::make_shared<RelationsArgs>();
  CLI::App* app = doa_eval.add_subcommand(
      "relations",
      "The relations metric (Kümmerle et al. 2009) of a TUM trajectory against a .relations "
      "file; exits 1 when too few relations find their poses.");
  app->add_option("--traj", args->traj_path, "the trajectory, TUM format")->required();
  app->add_option("--relations", args->relations_path, "the relations file")->required();
  app->add_option("--max-dt-s", args->options.max_stamp_difference_s,
                  "a relation stamp matches the nearest pose within this many seconds")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  app->add_option("--min-matched", args->min_matched,
                  "fraction of the relations that must match, else exit code 1")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  return {app, [args] { return RunRelations(*args); }};
}

}  // namespace doa::eval
