// doa-agent-eval: the DOA agent's evaluation table (tools/agent-eval/README.md). Prints the
// Markdown tables; --out also writes DIR/table.md and DIR/results.csv.
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "common/comma_list.h"
#include "common/command_line.h"
#include "common/source_paths.h"
#include "sim/scenario.h"
#include "slam/fusion.h"
#include "tools/agent-eval/agent_eval.h"

int main(int argc, char** argv) {
  using namespace doa::agent_eval;
  EvalOptions options;
  options.weights_path = std::string(doa::SourceDirectory()) + "/nn/models/doa-agent.doaw";
  for (const std::string& name : doa::sim::ListScenarios()) {
    if (name.rfind("eval-", 0) == 0) options.scenarios.push_back(name);
  }
  std::string scenarios;
  std::vector<std::uint64_t> seeds;
  std::string methods;
  std::string fusion;
  std::string out_dir;
  bool quiet = false;

  CLI::App app{
      "The DOA agent's evaluation table on the simulator's eval-* scenarios: every "
      "method through the same filter (tools/agent-eval/README.md).",
      "doa-agent-eval"};
  app.add_option("--weights", options.weights_path, ".doaw of the agent")->capture_default_str();
  app.add_option("--scenarios", scenarios,
                 "comma-separated scenario names (default: every eval-*)");
  app.add_option("--seeds", seeds, "simulator seeds, comma-separated; 0 = the scenario's own")
      ->delimiter(',');
  app.add_option("--methods", methods,
                 "comma-separated, from odometry,along-track,off,hessian,network,"
                 "network-fixed,oracle (default all)");
  std::string config_path = doa::slam::ShippedConfigPath();
  app.add_option("--config", config_path,
                 "the filter's settings: the [slam] tables of this file (the robot's operating "
                 "point)")
      ->capture_default_str();
  app.add_option("--filter-seed", options.filter_seed, "the filter's seed")->capture_default_str();
  app.add_option("--fusion-tolerance", options.fusion_score_tolerance,
                 "the filter's fusion_score_tolerance (default: FilterConfig's)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--fusion", fusion, "centroid | covariance | directional (default: the filter's)")
      ->check(CLI::IsMember({"centroid", "covariance", "directional"}));
  app.add_option("--oracle-factor", options.oracle_factor,
                 "a applied by the oracle on revolutions labelled degenerate")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--threads", options.threads, "methods run in parallel")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--out", out_dir, "also write DIR/table.md and DIR/results.csv");
  app.add_flag("--quiet", quiet, "no per-run progress lines");
  if (std::optional<int> code = doa::cli::Parse(app, argc, argv)) return *code;

  doa::Result<doa::slam::FilterConfig> filter = doa::slam::LoadOperatingPoint(config_path);
  if (!filter) {
    std::fprintf(stderr, "doa-agent-eval: %s\n", filter.error().message.c_str());
    return 2;
  }
  options.filter = *filter;
  if (!scenarios.empty()) options.scenarios = doa::SplitCommaList(scenarios);
  if (!seeds.empty()) options.seeds = seeds;
  if (!methods.empty()) options.methods = doa::SplitCommaList(methods);
  if (!fusion.empty()) options.fusion = doa::slam::ParseFusionMode(fusion);
  options.progress = !quiet;
  if (options.scenarios.empty() || options.methods.empty()) {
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
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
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
