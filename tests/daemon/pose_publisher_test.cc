#include "daemon/pose_publisher.h"

#include <gtest/gtest.h>

namespace doa::daemon {
namespace {

TEST(PosePublisherTest, ScanPosesAreNumberedOncePerNewPose) {
  PoseQuality quality = PoseQuality::kTracking;
  PosePublisher poses([&] { return quality; });
  Seqlock<ScanPose> scan;
  Seqlock<OdometrySample> odometry;
  odometry.Store(OdometrySample{5, Pose2D{1.0, 0.0, 0.0}, 0.0, 0.0});
  // Nothing before the first scan pose: no odometry pose to carry forward, quality none.
  EXPECT_FALSE(poses.OnScan(scan).has_value());
  EXPECT_FALSE(poses.OnOdometry(odometry, scan).has_value());
  EXPECT_EQ(poses.Quality(), PoseQuality::kNone);
  EXPECT_NE(poses.Reply().find("quality=none"), std::string::npos) << poses.Reply();

  scan.Store(ScanPose{10, Pose2D{2.0, 1.0, 0.0}, Pose2D{0.0, 0.0, 0.0}, 1});
  std::optional<PoseMessage> first = poses.OnScan(scan);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->kind, PoseKind::kScan);
  EXPECT_EQ(first->sequence, 1U);
  EXPECT_EQ(first->stamp_ns, 10);
  EXPECT_EQ(first->quality, PoseQuality::kTracking);
  EXPECT_FALSE(poses.OnScan(scan).has_value());  // the same pose is not published twice
  scan.Store(ScanPose{20, Pose2D{3.0, 1.0, 0.0}, Pose2D{0.0, 0.0, 0.0}, 2});
  EXPECT_EQ(poses.OnScan(scan)->sequence, 2U);
}

TEST(PosePublisherTest, TheOdometryPoseCarriesTheScanPoseForward) {
  PoseQuality quality = PoseQuality::kTracking;
  PosePublisher poses([&] { return quality; });
  Seqlock<ScanPose> scan;
  Seqlock<OdometrySample> odometry;
  scan.Store(ScanPose{10, Pose2D{2.0, 1.0, 0.0}, Pose2D{1.0, 0.0, 0.0}, 1});
  ASSERT_TRUE(poses.OnScan(scan).has_value());
  odometry.Store(OdometrySample{30, Pose2D{1.5, 0.0, 0.0}, 0.0, 0.0});
  quality = PoseQuality::kOdometryOnly;
  std::optional<PoseMessage> carried = poses.OnOdometry(odometry, scan);
  ASSERT_TRUE(carried.has_value());
  EXPECT_EQ(carried->kind, PoseKind::kOdometry);
  EXPECT_EQ(carried->sequence, 1U);
  EXPECT_EQ(carried->quality, PoseQuality::kOdometryOnly);
  EXPECT_DOUBLE_EQ(carried->pose.x_m, 2.5);  // 0.5 m driven since the scan
  EXPECT_DOUBLE_EQ(carried->pose.y_m, 1.0);
  EXPECT_FALSE(poses.OnOdometry(odometry, scan).has_value());
  // The reply is the newer pose (the odometry one here) at the quality of now.
  quality = PoseQuality::kHeld;
  const std::string reply = poses.Reply();
  EXPECT_NE(reply.find("kind=odometry"), std::string::npos) << reply;
  EXPECT_NE(reply.find("stamp_ns=30"), std::string::npos) << reply;
  EXPECT_NE(reply.find("quality=held"), std::string::npos) << reply;
}

}  // namespace
}  // namespace doa::daemon
