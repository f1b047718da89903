// Reproducibility of the committed goldens: doa-nn-golden with the default options must write
// byte-identical tests/nn/data/golden.doaw and golden_cases.txt (native only, needs libtorch).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "nn/torch_model/golden.h"
#include "tests/nn/test_support.h"

namespace doa::nn {
namespace {

std::string ReadAll(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return {};
  std::string bytes(static_cast<std::size_t>(size), '\0');
  std::ifstream in(path, std::ios::binary);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return in ? bytes : std::string();
}

TEST(GoldenRegenerationTest, CommittedGoldensAreReproducible) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("doa-nn-golden-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  GoldenOptions options;
  options.output_dir = dir.string();
  const Status status = GenerateGoldens(options);
  ASSERT_TRUE(status.ok()) << status.error().message;
  for (const char* name : {kGoldenWeightsFile, kGoldenCasesFile}) {
    const std::string fresh = ReadAll((dir / name).string());
    const std::string committed = ReadAll(testing::GoldenDir() + "/" + name);
    EXPECT_FALSE(fresh.empty());
    EXPECT_TRUE(fresh == committed) << name << " differs from the committed golden (regenerate "
                                    << "with doa-nn-golden --out tests/nn/data and review)";
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace doa::nn
