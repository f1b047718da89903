// Test fixture: a synthetic M10P stream written by the real encoder (M10pStreamWriter), with
// the ranges it planned, and a sink that keeps every decoded scan.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "common/laser_scan.h"
#include "drivers/m10p/m10p_stream_writer.h"
#include "drivers/m10p/scan_assembler.h"

namespace doa::m10p::testing {

struct TestStream {
  std::vector<std::uint8_t> bytes;
  std::vector<PacketRecord> index;
  std::vector<PacketPlan> plans;              // one per packet, as written
  std::vector<std::vector<double>> ranges_m;  // per packet, the ranges written
};

// A deterministic range for a beam: a smooth room-like profile in 0.3..12 m with every 37th
// beam missing (no return), so both conventions appear.
inline double TestRangeM(std::size_t global_point) {
  if (global_point % 37 == 5) return kNoReturnRange;
  return 0.3 + 6.0 * (1.0 + std::sin(0.01 * static_cast<double>(global_point)));
}

inline TestStream MakeTestStream(const StreamWriterOptions& options, std::size_t packets) {
  TestStream stream;
  M10pStreamWriter writer(options);
  std::size_t global_point = 0;
  for (std::size_t p = 0; p < packets; ++p) {
    const PacketPlan plan = writer.plan();
    std::vector<double> ranges(plan.point_count);
    for (double& r : ranges) r = TestRangeM(global_point++);
    stream.plans.push_back(plan);
    stream.ranges_m.push_back(ranges);
    stream.index.push_back(writer.AppendPacket(ranges, stream.bytes));
  }
  return stream;
}

class CollectingSink : public ScanSink {
 public:
  void OnScan(const LaserScan& scan) override { scans.push_back(scan); }
  void OnDeviceInfo(const DeviceInfoPacket& info) override { infos.push_back(info); }
  std::vector<LaserScan> scans;
  std::vector<DeviceInfoPacket> infos;
};

}  // namespace doa::m10p::testing
