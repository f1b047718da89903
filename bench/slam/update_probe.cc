// doa-slam-update-probe every|selection N: warms a 30-particle filter up on the M10P-like
// scene, then runs N updates. Run it under an instruction counter for two values of N (e.g.
// `valgrind --tool=callgrind` natively, or qemu-aarch64 with an instruction-counting plugin on
// the cross build): the difference in instructions divided by the difference in N is the cost
// of one update (slam/README.md, "Instruction count").
#include <cstdio>
#include <string>

#include "bench/slam/m10p_scene.h"
#include "common/command_line.h"

int main(int argc, char** argv) {
  using namespace doa::slam;
  std::string beams;
  int n = 0;
  constexpr int kWarmup = 20;
  CLI::App app{
      "Warms a 30-particle filter up on the M10P-like scene, then runs N updates: under "
      "an instruction counter, two values of N give the cost of one update "
      "(slam/README.md, \"Instruction count\").",
      "doa-slam-update-probe"};
  app.add_option("BEAMS", beams,
                 "every: GMapping's every beam; selection: the operating point's beam selection")
      ->required()
      ->check(CLI::IsMember({"every", "selection"}));
  app.add_option("N", n, "updates after the warm-up")->required()->check(CLI::Range(0, 300));
  if (std::optional<int> code = doa::cli::Parse(app, argc, argv)) return *code;
  const bench::Scene scene = bench::MakeScene(kWarmup + n);
  ParticleFilter filter(bench::M10pConfig(beams == "selection"), 42);
  double checksum = 0.0;
  for (std::size_t i = 0; i < scene.scans.size(); ++i) {
    if (filter.AddReading(scene.scans[i], scene.poses[i])) {
      checksum += filter.CompleteUpdate(0.0).neff;
    }
  }
  std::printf("updates=%llu checksum=%.6f\n",
              static_cast<unsigned long long>(filter.Stats().updates), checksum);
  return 0;
}
