// doa-nn-golden: writes the golden weights and cases (nn/torch_model/golden.h).
//   doa-nn-golden [--seed N] [--cases N] [--out DIR]
// The committed goldens in tests/nn/data are `doa-nn-golden --out tests/nn/data`.
#include <cstdio>
#include <string>

#include "common/command_line.h"
#include "nn/torch_model/golden.h"

int main(int argc, char** argv) {
  doa::nn::GoldenOptions options;
  CLI::App app{
      "Writes the network's golden weights and cases from the libtorch model "
      "(tests/nn/data holds `doa-nn-golden --out tests/nn/data`).",
      "doa-nn-golden"};
  app.add_option("--seed", options.seed, "random seed of the weights and cases")
      ->capture_default_str();
  app.add_option("--cases", options.cases, "golden cases written to the text file")
      ->capture_default_str();
  app.add_option("--out", options.output_dir, "the folder to write")->capture_default_str();
  if (std::optional<int> code = doa::cli::Parse(app, argc, argv)) return *code;
  if (const doa::Status status = doa::nn::GenerateGoldens(options); !status) {
    std::fprintf(stderr, "doa-nn-golden: %s\n", status.error().message.c_str());
    return 1;
  }
  std::printf("doa-nn-golden: wrote %s/%s and %s/%s\n", options.output_dir.c_str(),
              doa::nn::kGoldenWeightsFile, options.output_dir.c_str(), doa::nn::kGoldenCasesFile);
  return 0;
}
