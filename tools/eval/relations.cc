// doa-eval relations --traj FILE.tum --relations FILE
#include <cstdio>
#include <cstring>
#include <string>

#include "common/tum_trajectory.h"
#include "tools/eval/relations_metric.h"
#include "tools/eval/subcommands.h"

namespace doa::eval {

int RunRelations(int argc, char** argv) {
  std::string traj_path;
  std::string relations_path;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0) {
      std::puts("usage: doa-eval relations --traj FILE.tum --relations FILE");
      return 0;
    }
    if (i + 1 < argc && std::strcmp(argv[i], "--traj") == 0) {
      traj_path = argv[++i];
    } else if (i + 1 < argc && std::strcmp(argv[i], "--relations") == 0) {
      relations_path = argv[++i];
    } else {
      std::fprintf(stderr, "doa-eval relations: unknown or incomplete option '%s'\n", argv[i]);
      return 2;
    }
  }
  if (traj_path.empty() || relations_path.empty()) {
    std::fputs("doa-eval relations: --traj and --relations are required\n", stderr);
    return 2;
  }
  auto trajectory = ReadTumFile(traj_path);
  if (!trajectory.ok()) {
    std::fprintf(stderr, "doa-eval relations: %s\n", trajectory.error().message.c_str());
    return 1;
  }
  auto relations = ReadRelationsFile(relations_path);
  if (!relations.ok()) {
    std::fprintf(stderr, "doa-eval relations: %s\n", relations.error().message.c_str());
    return 1;
  }
  const RelationsResult r = EvaluateRelations(trajectory.value(), relations.value());
  std::printf("trans_sq_mean_m2=%.6f rot_sq_mean_deg2=%.6f\n", r.trans_sq_mean_m2,
              r.rot_sq_mean_deg2);
  std::printf(
      "relations=%zu unmatched=%zu trans_abs_mean_m=%.4f trans_abs_std_m=%.4f "
      "rot_abs_mean_deg=%.4f rot_abs_std_deg=%.4f\n",
      r.relations, r.unmatched, r.trans_abs_mean_m, r.trans_abs_std_m, r.rot_abs_mean_deg,
      r.rot_abs_std_deg);
  return r.relations > 0 ? 0 : 1;
}

}  // namespace doa::eval
