#include "daemon/control_protocol.h"

#include <gtest/gtest.h>

namespace doa::daemon {
namespace {

TEST(ControlProtocol, PoseLineRoundTrips) {
  PoseMessage message;
  message.kind = PoseKind::kOdometry;
  message.quality = PoseQuality::kOdometryOnly;
  message.sequence = 42;
  message.stamp_ns = 1'700'000'000'123'456'789;
  message.pose = {1.25, -3.5, 0.75};
  const std::string line = FormatPoseLine(message);
  EXPECT_EQ(line,
            "pose kind=odometry seq=42 stamp_ns=1700000000123456789 x_m=1.250000 y_m=-3.500000 "
            "yaw_rad=0.750000 quality=odometry-only");
  Result<PoseMessage> parsed = ParsePoseLine(line + "\n");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  EXPECT_EQ(parsed->kind, PoseKind::kOdometry);
  EXPECT_EQ(parsed->quality, PoseQuality::kOdometryOnly);
  EXPECT_EQ(parsed->sequence, 42U);
  EXPECT_EQ(parsed->stamp_ns, message.stamp_ns);
  EXPECT_EQ(parsed->pose, message.pose);
}

TEST(ControlProtocol, RejectsMalformedPoseLines) {
  EXPECT_FALSE(ParsePoseLine("status state=ok").ok());
  EXPECT_FALSE(
      ParsePoseLine("pose kind=scan seq=x stamp_ns=1 x_m=0 y_m=0 yaw_rad=0 quality=none").ok());
  EXPECT_FALSE(
      ParsePoseLine("pose kind=lidar seq=1 stamp_ns=1 x_m=0 y_m=0 yaw_rad=0 quality=none").ok());
  EXPECT_FALSE(ParsePoseLine("pose kind=scan seq=1 stamp_ns=1 x_m=0 yaw_rad=0 quality=none").ok());
  EXPECT_FALSE(ParseReplyLine("status novalue").ok());
}

TEST(ControlProtocol, ParsesCommands) {
  Result<Command> pose = ParseCommand("pose\n");
  ASSERT_TRUE(pose.ok());
  EXPECT_EQ(pose->kind, CommandKind::kPose);
  Result<Command> save = ParseCommand("save-map /tmp/office\r\n");
  ASSERT_TRUE(save.ok());
  EXPECT_EQ(save->kind, CommandKind::kSaveMap);
  EXPECT_EQ(save->argument, "/tmp/office");
  EXPECT_FALSE(ParseCommand("save-map").ok());
  EXPECT_FALSE(ParseCommand("status now").ok());
  Result<Command> unknown = ParseCommand("reboot please");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("reboot"), std::string::npos);
}

TEST(ControlProtocol, EscapesValues) { EXPECT_EQ(EscapeValue("a b=c\nd"), "a_b_c_d"); }

}  // namespace
}  // namespace doa::daemon
