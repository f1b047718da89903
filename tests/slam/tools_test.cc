// The filter's edges: configuration (validation, TOML), degeneracy sources, map export and the
// relations metric.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/source_paths.h"
#include "slam/degeneracy_source.h"
#include "slam/filter_config_toml.h"
#include "slam/fusion.h"
#include "slam/map_export.h"
#include "tools/eval/relations_metric.h"

namespace doa::slam {
namespace {

TEST(FilterConfig, DefaultsAreSlamGmappings) {
  const FilterConfig c;
  EXPECT_EQ(c.particles, 30);
  EXPECT_DOUBLE_EQ(c.delta_m, 0.05);
  EXPECT_DOUBLE_EQ(c.linear_update_m, 1.0);
  EXPECT_DOUBLE_EQ(c.angular_update_rad, 0.5);
  EXPECT_DOUBLE_EQ(c.matcher.sigma, 0.05);
  EXPECT_DOUBLE_EQ(c.matcher.lsigma, 0.075);
  EXPECT_DOUBLE_EQ(c.ogain, 3.0);
  EXPECT_DOUBLE_EQ(c.motion.srt, 0.2);
  EXPECT_TRUE(ValidateFilterConfig(c).ok());
}

TEST(FilterConfig, ValidationNamesTheField) {
  FilterConfig c;
  c.resample_threshold = 1.5;
  Status s = ValidateFilterConfig(c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("resample_threshold"), std::string::npos);
  c = FilterConfig{};
  c.max_range_m = 10.0;
  c.max_urange_m = 20.0;
  s = ValidateFilterConfig(c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("max_urange_m"), std::string::npos);
}

TEST(FilterConfigToml, FormatReadsBackToTheSameConfig) {
  FilterConfig c;
  c.delta_m = 0.1;
  c.linear_update_m = 1.0 / 3.0;  // not a short decimal: must still read back exactly
  c.fusion = FusionMode::kDegenerateDirection;
  c.beams.match_beams = 123;
  c.beams.one_per_cell_m = 0.05;
  c.matcher.free_cell_check = true;
  c.laser_mount = {0.1, -0.2, 0.3};
  FilterConfig back;
  const Status s = ApplyFilterConfigToml(FormatFilterConfigToml(c), "formatted", back);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(FormatFilterConfigToml(back), FormatFilterConfigToml(c));
  EXPECT_EQ(back.linear_update_m, c.linear_update_m);
  EXPECT_EQ(back.fusion, FusionMode::kDegenerateDirection);
  EXPECT_EQ(back.laser_mount, c.laser_mount);
}

TEST(FilterConfigToml, AppliesKeysAndRejectsUnknownOnes) {
  FilterConfig c;
  const Status ok = ApplyFilterConfigToml(R"(
[slam]
particles = 12
linear_update_m = 0.05
fusion = "covariance"
temper_likelihood = false
[slam.matcher]
sigma = 0.04
[slam.beams]
match_beams = 200
thin_rays = true
[slam.motion]
srr = 0.05
[other_component]
anything = 1
)",
                                          "test.toml", c);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(c.particles, 12);
  EXPECT_DOUBLE_EQ(c.linear_update_m, 0.05);
  EXPECT_EQ(c.fusion, FusionMode::kCovarianceWeighted);
  EXPECT_FALSE(c.temper_likelihood);
  EXPECT_EQ(c.beams.match_beams, 200);
  EXPECT_TRUE(c.beams.thin_rays);
  EXPECT_DOUBLE_EQ(c.matcher.sigma, 0.04);
  EXPECT_DOUBLE_EQ(c.motion.srr, 0.05);
  EXPECT_DOUBLE_EQ(c.angular_update_rad, 0.5);  // untouched

  for (const auto& [text, expect] : {
           std::pair{"[slam]\nparticle = 3\n", "slam.particle"},
           std::pair{"[slam.matcher]\nsigma = \"x\"\n", "slam.matcher.sigma"},
           std::pair{"[slam]\nparticles = 0\n", "particles"},
           std::pair{"[slam]\nfusion = \"magic\"\n", "slam.fusion"},
           std::pair{"[slam\n", "test.toml:1"},
       }) {
    FilterConfig d;
    const Status s = ApplyFilterConfigToml(text, "test.toml", d);
    ASSERT_FALSE(s.ok()) << text;
    EXPECT_NE(s.error().message.find(expect), std::string::npos) << s.error().message;
    EXPECT_EQ(d.particles, 30) << "a failed load leaves the config unchanged";
  }
}

TEST(FilterConfigToml, ShippedRealLogConfigLoads) {
  FilterConfig c;
  const Status s = LoadFilterConfigFile(
      std::string(doa::SourceDirectory()) + "/tools/offline/real-logs.toml", c);
  ASSERT_TRUE(s.ok()) << s.error().message;
}

ParticleRecord Record(double ux, double uy, double zx, double zy) {
  ParticleRecord r;
  r.motion_pose = {ux, uy, 0.0};
  r.matched_pose = {zx, zy, 0.0};
  return r;
}

TEST(Fusion, CentroidShiftIsEquation12) {
  const std::vector<ParticleRecord> p = {Record(0, 0, 1, 0), Record(0, 1, 1, 1), Record(1, 0, 2, 0),
                                         Record(1, 1, 2, 1)};
  const CloudCentroids c = ComputeCentroids(p);
  EXPECT_NEAR(c.g_u.x(), 0.5, 1e-12);
  EXPECT_NEAR(c.g_z.x(), 1.5, 1e-12);
  EXPECT_NEAR(FusedCentroid(FusionMode::kCentroidShift, 0.0, p, c, 1e-4).x(), 1.5, 1e-12);
  EXPECT_NEAR(FusedCentroid(FusionMode::kCentroidShift, 0.25, p, c, 1e-4).x(), 1.25, 1e-12);
  EXPECT_NEAR(FusedCentroid(FusionMode::kCentroidShift, 1.0, p, c, 1e-4).x(), 0.5, 1e-12);
  // Equal covariances: the covariance-weighted form reduces to the same interpolation.
  EXPECT_NEAR(FusedCentroid(FusionMode::kCovarianceWeighted, 0.25, p, c, 1e-4).x(), 1.25, 1e-9);
}

TEST(Fusion, CovarianceFormTrustsTheTighterCloud) {
  // p_z spread widely along x (degenerate), p_u tight: at a = 0.5 g_c lands nearer to g_u in x.
  std::vector<ParticleRecord> p;
  for (int i = 0; i < 10; ++i)
    p.push_back(Record(0.01 * i, 0.01 * (i % 2), 1.0 + 0.5 * (i - 4.5), 0.01 * (i % 2)));
  const CloudCentroids c = ComputeCentroids(p);
  const Eigen::Vector2d g = FusedCentroid(FusionMode::kCovarianceWeighted, 0.5, p, c, 1e-6);
  EXPECT_LT(std::abs(g.x() - c.g_u.x()), 0.1 * std::abs(c.g_z.x() - c.g_u.x()));
}

UpdateRecord WithHessians(std::vector<ParticleRecord>& storage, double hxx, double hyy) {
  storage.assign(4, ParticleRecord{});
  for (ParticleRecord& r : storage) r.match_hessian.diagonal() << hxx, hyy, 1.0;
  UpdateRecord u;
  u.particles = storage;
  return u;
}

TEST(DegeneracySources, HessianRuleNormalisesAndThresholds) {
  std::vector<ParticleRecord> storage;
  HessianSource source(0.7);
  const UpdateRecord round = WithHessians(storage, 100.0, 90.0);
  EXPECT_NEAR(HessianSource::NormalisedDegeneracy(round), 0.1, 1e-12);
  EXPECT_EQ(source.FactorFor(round), 0.0);
  const UpdateRecord corridor = WithHessians(storage, 2.0, 100.0);
  EXPECT_NEAR(HessianSource::NormalisedDegeneracy(corridor), 0.98, 1e-12);
  EXPECT_NEAR(source.FactorFor(corridor), 0.98, 1e-12);
  const UpdateRecord flat = WithHessians(storage, 0.0, 0.0);
  EXPECT_EQ(HessianSource::NormalisedDegeneracy(flat), 1.0);
}

TEST(DegeneracySources, OracleUsesTheNearestLabel) {
  // Out of order on purpose: the source sorts its labels.
  OracleSource oracle(
      {{3'000'000'000, false, 0.2}, {1'000'000'000, false, 0.1}, {2'000'000'000, true, 0.9}}, 0.8);
  UpdateRecord u;
  u.stamp_ns = 2'100'000'000;
  EXPECT_DOUBLE_EQ(oracle.FactorFor(u), 0.8);
  u.stamp_ns = 2'600'000'000;
  EXPECT_DOUBLE_EQ(oracle.FactorFor(u), 0.0);
  u.stamp_ns = 90'000'000'000;  // far from every label
  EXPECT_DOUBLE_EQ(oracle.FactorFor(u), 0.0);
}

TEST(DegeneracySources, FactoryKnowsTheBuiltins) {
  const auto entries = BuiltinDegeneracySources();
  auto off = FindDegeneracySource(entries, "off");
  ASSERT_TRUE(off.ok());
  EXPECT_EQ(off.value()->make({}).value()->Name(), "off");
  auto hessian = FindDegeneracySource(entries, "hessian");
  ASSERT_TRUE(hessian.ok());
  EXPECT_TRUE(hessian.value()->needs_hessian);
  auto oracle = FindDegeneracySource(entries, "oracle");
  ASSERT_TRUE(oracle.ok());
  EXPECT_FALSE(oracle.value()->make({}).ok());  // needs the labels (the caller reads the file)
  DegeneracySourceOptions labelled;
  labelled.oracle_labels = std::vector<DegeneracyLabel>{{1'000'000'000, true, 0.9}};
  auto made = oracle.value()->make(labelled);
  ASSERT_TRUE(made.ok()) << made.error().message;
  UpdateRecord u;
  u.stamp_ns = 1'000'000'000;
  EXPECT_DOUBLE_EQ(made.value()->FactorFor(u), labelled.oracle_factor);
  auto unknown = FindDegeneracySource(entries, "magic");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("off|constant|hessian|oracle"), std::string::npos);
}

TEST(MapExport, RendersPgmYamlAndPng) {
  TilePool pool;
  OccupancyGrid map(pool, 0.05);
  map.EnsureWindow(OccupancyGrid::WindowCovering(map.window(), -10, -10, 10, 10));
  map.AddVisit(-2, 0);
  map.AddHit(3, 1, 0.15, 0.05);
  const MapImage image = RenderMap(map);
  ASSERT_EQ(image.width, 6);
  ASSERT_EQ(image.height, 2);
  EXPECT_NEAR(image.origin_x_m, -0.125, 1e-12);
  EXPECT_NEAR(image.origin_y_m, -0.025, 1e-12);
  EXPECT_EQ(image.pixels[0 * 6 + 5], kPixelOccupied);  // (3, 1): top row, last column
  EXPECT_EQ(image.pixels[1 * 6 + 0], kPixelFree);      // (−2, 0): bottom row, first column
  EXPECT_EQ(image.pixels[1 * 6 + 3], kPixelUnknown);
  const std::string pgm = EncodePgm(image);
  EXPECT_EQ(pgm.rfind("P5\n", 0), 0U);
  EXPECT_EQ(pgm.size() - pgm.find("255\n") - 4, 12U);
  EXPECT_NE(MapYaml(image, "map.pgm").find("origin: [-0.125000, -0.025000, 0.0]"),
            std::string::npos);
  auto png = EncodePng(image);
  ASSERT_TRUE(png.ok());
  EXPECT_EQ(png->substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png->substr(12, 4), "IHDR");
  EXPECT_EQ(png->substr(png->size() - 8, 4), "IEND");
}

}  // namespace
}  // namespace doa::slam

namespace doa::eval {
namespace {

TEST(RelationsMetric, PerfectAndPerturbedTrajectories) {
  const auto relations = ParseRelations(
      "# t1 t2 dx dy dz roll pitch yaw\n"
      "1.000000 2.000000 1.0 0.0 0 0 0 0.1\n"
      "2.000000 3.000000 1.0 0.0 0 0 0 0\n"
      "3.000000 9.000000 1.0 0.0 0 0 0 0\n",
      "r");
  ASSERT_TRUE(relations.ok());
  Trajectory t = {{1.0, {0, 0, 0}}, {2.0, {1, 0, 0.1}}, {3.0, Compose({1, 0, 0.1}, {1, 0, 0})}};
  RelationsResult r = EvaluateRelations(t, relations.value());
  EXPECT_EQ(r.relations, 2U);
  EXPECT_EQ(r.unmatched, 1U);  // no pose at t = 9
  EXPECT_NEAR(r.trans_abs_mean_m, 0.0, 1e-9);
  EXPECT_NEAR(r.rot_abs_mean_deg, 0.0, 1e-9);
  t[2].pose = Compose(t[1].pose, {1.0, 0.1, 0.0});  // 10 cm sideways error on the second one
  r = EvaluateRelations(t, relations.value());
  EXPECT_NEAR(r.trans_abs_mean_m, 0.05, 1e-9);
  EXPECT_NEAR(r.trans_abs_std_m, 0.05, 1e-9);
  EXPECT_FALSE(ParseRelations("1 2 3\n", "bad").ok());
}

// A relations file with 5-decimal stamps against a trajectory stamped to the microsecond: each
// end is matched to the nearest pose within the tolerance, not by exact stamp.
TEST(RelationsMetric, MatchesTheNearestPoseWithinTheTolerance) {
  const auto relations = ParseRelations(
      "1.00001 2.00001 1.0 0.0 0 0 0 0\n"
      "2.00001 3.00001 1.0 0.0 0 0 0 0\n",
      "r");
  ASSERT_TRUE(relations.ok());
  const Trajectory t = {{1.000013, {0, 0, 0}}, {2.000007, {1, 0, 0}}, {3.004, {2, 0, 0}}};
  RelationsResult r = EvaluateRelations(t, relations.value());
  EXPECT_EQ(r.relations, 1U);  // 3.00001 is 4 ms from 3.004: beyond the default 1 ms
  EXPECT_EQ(r.unmatched, 1U);
  EXPECT_NEAR(r.trans_abs_mean_m, 0.0, 1e-9);
  RelationsOptions loose;
  loose.max_stamp_difference_s = 0.005;
  r = EvaluateRelations(t, relations.value(), loose);
  EXPECT_EQ(r.relations, 2U);
  EXPECT_EQ(r.unmatched, 0U);
}

}  // namespace
}  // namespace doa::eval
