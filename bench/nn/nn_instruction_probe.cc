// doa-nn-instruction-probe ENGINE N: runs N per-update inferences (encode the current token,
// attend over the cached previous one) of ENGINE = float|float-reference|fixed|fixed-reference
// on the golden weights. Run it under `qemu-aarch64 -singlestep -d exec,nochain` for two values
// of N: the difference in executed instructions divided by the difference in N is the cost of
// one inference on aarch64 (nn/README.md, "Instruction count").
#include <cstdio>
#include <string>

#include "common/command_line.h"
#include "common/source_paths.h"
#include "nn/engine/fixed_engine.h"
#include "nn/engine/float_engine.h"
#include "nn/engine/quantize.h"
#include "nn/weights/network_file.h"

int main(int argc, char** argv) {
  using namespace doa::nn;
  std::string engine;
  int n = 0;
  CLI::App app{
      "Runs N per-update inferences (encode the current token, attend over the cached "
      "previous one) on the golden weights: under qemu-aarch64 -singlestep -d "
      "exec,nochain, two values of N give the cost of one inference (nn/README.md, "
      "\"Instruction count\").",
      "doa-nn-instruction-probe"};
  app.add_option("ENGINE", engine, "the engine and its kernels")
      ->required()
      ->check(CLI::IsMember({"float", "float-reference", "fixed", "fixed-reference"}));
  app.add_option("N", n, "inferences")->required()->check(CLI::NonNegativeNumber);
  if (std::optional<int> code = doa::cli::Parse(app, argc, argv)) return *code;
  auto weights =
      ReadNetworkFile(std::string(doa::SourceDirectory()) + "/tests/nn/data/golden.doaw");
  if (!weights) {
    std::fprintf(stderr, "%s\n", weights.error().message.c_str());
    return 1;
  }
  const KernelKind kernel = engine.find("reference") != std::string::npos ? KernelKind::kReference
                                                                          : KernelKind::kOptimized;
  TokenInput token;
  for (std::size_t i = 0; i < token.values.size(); ++i)
    token.values[i] = 0.01F * static_cast<float>(i % 17) - 0.08F;
  double sum = 0.0;
  if (engine.rfind("float", 0) == 0) {
    const FloatEngine e(**weights, kernel);
    FloatTokenFeatures previous;
    FloatTokenFeatures current;
    e.Encode(token, &previous);
    for (int i = 0; i < n; ++i) {
      token.values[0] = static_cast<float>(i) * 1e-3F;
      e.Encode(token, &current);
      sum += static_cast<double>(e.Decide(current, previous));
      previous = current;
    }
  } else {
    auto quant = QuantizeNetwork(**weights);
    if (!quant) return 1;
    const FixedEngine e(**quant, kernel);
    FixedTokenFeatures previous;
    FixedTokenFeatures current;
    e.Encode(token, &previous);
    for (int i = 0; i < n; ++i) {
      token.values[0] = static_cast<float>(i) * 1e-3F;
      e.Encode(token, &current);
      sum += static_cast<double>(e.Decide(current, previous));
      previous = current;
    }
  }
  std::printf("%s x%d: sum a = %.6f\n", engine.c_str(), n, sum);
  return 0;
}
