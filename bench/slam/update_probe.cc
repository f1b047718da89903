// doa-slam-update-probe every|selection N: warms a 30-particle filter up on the M10P-like
// scene, then runs N updates. Run it under an instruction counter for two values of N (e.g.
// `valgrind --tool=callgrind` natively, or qemu-aarch64 with an instruction-counting plugin on
// the cross build): the difference in instructions divided by the difference in N is the cost
// of one update (slam/README.md, "Instruction count").
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "bench/slam/m10p_scene.h"

int main(int argc, char** argv) {
  using namespace doa::slam;
  const std::string_view beams = argc == 3 ? argv[1] : "";
  const int n = argc == 3 ? std::atoi(argv[2]) : -1;
  constexpr int kWarmup = 20;
  if ((beams != "every" && beams != "selection") || n < 0 || n > 300) {
    std::fprintf(stderr,
                 "usage: doa-slam-update-probe every|selection N   (0 <= N <= 300; every: "
                 "GMapping's every beam, selection: the operating point's)\n");
    return 2;
  }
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
