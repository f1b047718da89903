// doa-inspect: decode sensor captures through the real drivers (see tools/inspect/inspect.h).
#include <iostream>
#include <string>

#include "common/command_line.h"
#include "tools/inspect/inspect.h"

namespace {

int Fail(const std::string& message) {
  std::cerr << "doa-inspect: " << message << "\n";
  return 1;
}

int MakeSample(const std::string& dir) {
  const doa::Status status = doa::inspect::WriteSample(dir);
  if (!status.ok()) return Fail(status.error().message);
  std::cout << "wrote " << dir << "/m10p.bin, m10p.index, odom.candump\n";
  return 0;
}

int InspectM10p(const std::string& path, const doa::inspect::M10pInspectOptions& options) {
  const auto summary = doa::inspect::InspectM10p(path, options, std::cout);
  if (!summary.ok()) return Fail(summary.error().message);
  std::cout << doa::inspect::FormatM10pSummary(*summary) << "\n";
  return 0;
}

int InspectCandump(const std::string& path, const doa::inspect::CandumpInspectOptions& options) {
  const auto summary = doa::inspect::InspectCandump(path, options, std::cout);
  if (!summary.ok()) return Fail(summary.error().message);
  std::cout << doa::inspect::FormatCandumpSummary(*summary) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Decodes sensor captures through the real drivers. The last line of m10p and "
      "candump output is machine readable.",
      "doa-inspect"};
  app.require_subcommand(1);
  std::string path;

  doa::inspect::M10pInspectOptions m10p_options;
  bool counter_clockwise = false;
  bool m10p_quiet = false;
  CLI::App* m10p = app.add_subcommand("m10p", "An M10P byte stream: scans, drops, resyncs, rates.");
  m10p->add_option("FILE", path, "the byte stream (m10p.bin)")->required();
  m10p->add_option("--index", m10p_options.index_path,
                   "timing index (default: FILE's sibling m10p.index if FILE is m10p.bin, else "
                   "the link rate)");
  m10p->add_flag("--counter-clockwise", counter_clockwise, "the lidar turns counter-clockwise");
  m10p->add_option("--angle-offset-deg", m10p_options.geometry.angle_offset_deg,
                   "angle of the lidar's 0° mark in the sensor frame, degrees")
      ->capture_default_str();
  m10p->add_flag("--high-reflection", m10p_options.geometry.high_reflection_mode,
                 "the packets carry the high-reflection flag");
  m10p->add_flag("--quiet", m10p_quiet, "no per-scan lines");

  doa::inspect::CandumpInspectOptions candump_options;
  bool candump_quiet = false;
  CLI::App* candump = app.add_subcommand(
      "candump", "A candump log: AgileX frames and the odometry they integrate.");
  candump->add_option("FILE", path, "the candump log")->required();
  candump
      ->add_option("--track-width-m", candump_options.odometry.effective_track_width_m,
                   "effective track width of the odometry, m")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  candump->add_flag("--skip-bad-lines", candump_options.skip_bad_lines,
                    "skip unreadable lines instead of stopping");
  candump->add_flag("--quiet", candump_quiet, "no per-frame lines");

  CLI::App* make_sample =
      app.add_subcommand("make-sample", "Writes m10p.bin, m10p.index and odom.candump to DIR.");
  make_sample->add_option("DIR", path, "the folder")->required();

  if (std::optional<int> code = doa::cli::Parse(app, argc, argv)) return *code;
  m10p_options.geometry.clockwise = !counter_clockwise;
  m10p_options.per_scan_lines = !m10p_quiet;
  candump_options.per_frame_lines = !candump_quiet;
  return doa::cli::RunGiven({{m10p, [&] { return InspectM10p(path, m10p_options); }},
                             {candump, [&] { return InspectCandump(path, candump_options); }},
                             {make_sample, [&] { return MakeSample(path); }}});
}
