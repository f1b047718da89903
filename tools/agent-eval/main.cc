// doa-agent-eval: the DOA agent's evaluation table (tools/agent-eval/README.md).
//   doa-agent-eval [--weights FILE.doaw] [--scenarios A,B] [--seeds 0,1001] [--methods M,N]
//                  [--beam-step K] [--register-beam-step K] [--filter-seed S] [--threads N] [--out
//                  DIR] [--quiet]
// Prints the Markdown tables; --out also writes DIR/table.md and DIR/results.csv.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "common/comma_list.h"
#include "common/source_paths.h"
#include "sim/scenario.h"
#include "tools/agent-eval/agent_eval.h"

namespace {

constexpr const char* kUsage =
    "usage: doa-agent-eval [options]\n"
    "  --weights FILE     .doaw of the agent (default nn/models/doa-agent.doaw in the source "
    "tree)\n"
    "  --scenarios A,B    default: every eval-* scenario\n"
    "  --seeds S,T        simulator seeds; 0 = the scenario's own (default 0)\n"
    "  --methods M,N      off,hessian,network,network-fixed,oracle (default all)\n"
    "  --beam-step K      match every K-th beam (default: the scenario's [evaluation] hint, 4)\n"
    "  --register-beam-step K  trace every K-th beam into the map (default 1)\n"
    "  --filter-seed S    the filter's seed (default 42)\n"
    "  --fusion-tolerance T  the filter's fusion_score_tolerance (default: FilterConfig's)\n"
    "  --threads N        methods run in parallel (default 2)\n"
    "  --out DIR          also write DIR/table.md and DIR/results.csv\n"
    "  --quiet            no per-run progress lines\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace doa::agent_eval;
  EvalOptions options;
  options.weights_path = std::string(doa::SourceDirectory()) + "/nn/models/doa-agent.doaw";
  for (const std::string& name : doa::sim::ListScenarios()) {
    if (name.rfind("eval-", 0) == 0) options.scenarios.push_back(name);
  }
  std::string out_dir;
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& flag = args[i];
      if (flag == "--help" || flag == "-h") {
        std::fputs(kUsage, stdout);
        return 0;
      }
      if (flag == "--quiet") {
        options.progress = false;
        continue;
      }
      if (i + 1 >= args.size()) {
        std::fprintf(stderr, "doa-agent-eval: %s needs a value (or is unknown)\n%s", flag.c_str(),
                     kUsage);
        return 2;
      }
      const std::string& v = args[++i];
      if (flag == "--weights") {
        options.weights_path = v;
      } else if (flag == "--scenarios") {
        options.scenarios = doa::SplitCommaList(v);
      } else if (flag == "--seeds") {
        options.seeds.clear();
        for (const std::string& s : doa::SplitCommaList(v)) options.seeds.push_back(std::stoull(s));
      } else if (flag == "--methods") {
        options.methods = doa::SplitCommaList(v);
      } else if (flag == "--beam-step") {
        options.filter.beam_step = std::stoi(v);
      } else if (flag == "--register-beam-step") {
        options.filter.register_beam_step = std::stoi(v);
      } else if (flag == "--fusion-tolerance") {
        options.fusion_score_tolerance = std::stod(v);
      } else if (flag == "--filter-seed") {
        options.filter_seed = std::stoull(v);
      } else if (flag == "--threads") {
        options.threads = std::stoi(v);
      } else if (flag == "--out") {
        out_dir = v;
      } else {
        std::fprintf(stderr, "doa-agent-eval: unknown option %s\n%s", flag.c_str(), kUsage);
        return 2;
      }
    }
  } catch (const std::exception&) {
    std::fprintf(stderr, "doa-agent-eval: a numeric option has a bad value\n%s", kUsage);
    return 2;
  }
  if (options.scenarios.empty() || options.seeds.empty() || options.methods.empty()) {
    std::fputs("doa-agent-eval: nothing to evaluate\n", stderr);
    return 2;
  }
  auto results = RunEvaluation(options);
  if (!results) {
    std::fprintf(stderr, "doa-agent-eval: %s\n", results.error().message.c_str());
    return 1;
  }
  const std::string table = FormatTables(*results);
  std::fputs(table.c_str(), stdout);
  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    for (const auto& [name, text] : {std::pair{std::string("/table.md"), table},
                                     std::pair{std::string("/results.csv"), FormatCsv(*results)}}) {
      if (doa::Status s = doa::WriteFileAtomically(out_dir + name, text); !s.ok()) {
        std::fprintf(stderr, "doa-agent-eval: %s\n", s.error().message.c_str());
        return 1;
      }
    }
  }
  return 0;
}
