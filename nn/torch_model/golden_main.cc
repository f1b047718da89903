// doa-nn-golden: writes the golden weights and cases (nn/torch_model/golden.h).
//   doa-nn-golden [--seed N] [--cases N] [--out DIR]
// The committed goldens in tests/nn/data are `doa-nn-golden --out tests/nn/data`.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "nn/torch_model/golden.h"

int main(int argc, char** argv) {
  doa::nn::GoldenOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--seed" && has_value) {
      options.seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (arg == "--cases" && has_value) {
      options.cases = std::atoi(argv[++i]);
    } else if (arg == "--out" && has_value) {
      options.output_dir = argv[++i];
    } else {
      std::fprintf(stderr, "usage: doa-nn-golden [--seed N] [--cases N] [--out DIR]\n");
      return 2;
    }
  }
  if (const doa::Status status = doa::nn::GenerateGoldens(options); !status) {
    std::fprintf(stderr, "doa-nn-golden: %s\n", status.error().message.c_str());
    return 1;
  }
  std::printf("doa-nn-golden: wrote %s/%s and %s/%s\n", options.output_dir.c_str(),
              doa::nn::kGoldenWeightsFile, options.output_dir.c_str(), doa::nn::kGoldenCasesFile);
  return 0;
}
