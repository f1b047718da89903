#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <vector>

#include "common/atomic_file.h"
#include "common/laser_scan.h"
#include "drivers/can_odom/agilex_frames.h"
#include "drivers/can_odom/candump_log.h"
#include "drivers/m10p/m10p_index.h"
#include "drivers/m10p/m10p_stream_writer.h"
#include "tools/inspect/inspect.h"

namespace doa::inspect {
namespace {

// Distance from the centre of a 4 m × 3 m room to its walls along `angle_rad`, with a doorway
// (nothing within range) on the left wall.
double RoomRangeM(double angle_rad) {
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  if (std::abs(angle_rad - std::numbers::pi / 2) < 0.1) return kNoReturnRange;
  const double to_x = std::abs(c) > 1e-12 ? 2.0 / std::abs(c) : 1e9;
  const double to_y = std::abs(s) > 1e-12 ? 1.5 / std::abs(s) : 1e9;
  return std::min(to_x, to_y);
}

Status WriteLidar(const std::string& folder) {
  m10p::StreamWriterOptions options;
  options.start_ns = 1'000'000'000;
  m10p::M10pStreamWriter writer(options);
  std::vector<std::uint8_t> bytes;
  std::vector<m10p::PacketRecord> index;
  std::vector<double> ranges;
  for (int packet = 0; packet < 2 * 24; ++packet) {
    const m10p::PacketPlan& plan = writer.plan();
    ranges.assign(plan.point_count, 0.0);
    for (std::size_t k = 0; k < plan.point_count; ++k)
      ranges[k] = RoomRangeM(plan.scan_angle_rad[k]);
    index.push_back(writer.AppendPacket(ranges, bytes));
  }
  Status status = WriteFileAtomically(
      folder + "/m10p.bin",
      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  if (!status.ok()) return status;
  return m10p::WriteM10pIndexFile(folder + "/m10p.index", index);
}

Status WriteOdometry(const std::string& folder) {
  using can_odom::CanFrame;
  namespace agilex = can_odom::agilex;
  constexpr double kTrackWidthM = can_odom::WheelOdometryOptions{}.effective_track_width_m;
  std::vector<CanFrame> frames;
  double left_m = 0.0;
  double right_m = 0.0;
  std::uint8_t counter = 0;
  // 1 s straight at 0.3 m/s, then a quarter turn in place in 2 s: 150 steps of 20 ms.
  for (int step = 0; step <= 150; ++step) {
    const std::int64_t stamp = 1'000'000'000 + std::int64_t{step} * 20'000'000;
    double linear_mps = 0.0;
    double angular_radps = 0.0;
    if (step > 0 && step <= 50) {
      linear_mps = 0.3;
    } else if (step > 50) {
      angular_radps = (std::numbers::pi / 2) / 2.0;
    }
    left_m += (linear_mps - angular_radps * kTrackWidthM / 2) * 0.02;
    right_m += (linear_mps + angular_radps * kTrackWidthM / 2) * 0.02;
    frames.push_back(
        agilex::EncodeWheelOdometers({static_cast<std::int32_t>(std::lround(left_m * 1000)),
                                      static_cast<std::int32_t>(std::lround(right_m * 1000))},
                                     stamp));
    frames.push_back(
        agilex::EncodeMotionState({static_cast<std::int16_t>(std::lround(linear_mps * 1000)),
                                   static_cast<std::int16_t>(std::lround(angular_radps * 1000)), 0},
                                  stamp + 500'000));
    if (step % 5 == 0) {
      agilex::SystemState state;
      state.battery_voltage_dv = 252;
      state.rolling_counter = counter++;
      frames.push_back(agilex::EncodeSystemState(state, stamp + 1'000'000));
    }
    if (step == 75) {
      CanFrame other;  // some other node on the bus
      other.stamp_ns = stamp + 1'500'000;
      other.id = 0x500;
      other.dlc = 2;
      other.data = {0xBE, 0xEF};
      frames.push_back(other);
    }
  }
  return can_odom::WriteCandumpFile(folder + "/odom.candump", frames, "can0");
}

}  // namespace

Status WriteSample(const std::string& folder) {
  std::error_code error;
  std::filesystem::create_directories(folder, error);
  if (error) return Error{"cannot create " + folder + ": " + error.message()};
  Status lidar = WriteLidar(folder);
  if (!lidar.ok()) return lidar;
  return WriteOdometry(folder);
}

}  // namespace doa::inspect
