// rl/guideline: Hermite curves and arc length against closed forms, resampling, orientation
// conventions, the shipped stunt files (library and `umv guideline check`), and every
// malformed stunt file with its error.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "rl/guideline.h"
#include "umv_cli.h"

namespace rl {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// ---- curves ---------------------------------------------------------------------------------

TEST(HermiteTest, PointAtEndsAndMiddleMatchesHandValues) {
  const Vec3 x0(0, 0, 0), m0(1, 2, 0), x1(2, 0, 1), m1(0, 1, -1);
  EXPECT_TRUE(HermitePoint(x0, m0, x1, m1, 0.0).isApprox(x0));
  EXPECT_TRUE(HermitePoint(x0, m0, x1, m1, 1.0).isApprox(x1));
  // u = 0.5: 0.5 x0 + 0.125 m0 + 0.5 x1 - 0.125 m1
  const Vec3 mid = HermitePoint(x0, m0, x1, m1, 0.5);
  EXPECT_NEAR(mid.x(), 1.125, 1e-15);
  EXPECT_NEAR(mid.y(), 0.125, 1e-15);
  EXPECT_NEAR(mid.z(), 0.625, 1e-15);
}

// x(u) = 4u^3 - 6u^2 + 3u: a straight line of length 1, traversed non-uniformly
// (dx/du = 3 (2u - 1)^2 stops at u = 0.5)
HermiteChain StraightNonUniform() {
  return {{Vec3(0, 0, 0), Vec3(1, 0, 0)}, {Vec3(3, 0, 0), Vec3(3, 0, 0)}};
}

TEST(HermiteTest, StraightSegmentHasLengthOneAndResamplesUniformly) {
  const DenseCurve dense = SampleHermite(StraightNonUniform(), 1001);
  ASSERT_EQ(dense.points.size(), 1001u);
  ASSERT_EQ(dense.arc.size(), 1001u);
  EXPECT_NEAR(dense.length(), 1.0, 1e-12);
  EXPECT_NEAR(dense.points[250].x(), 0.4375, 1e-12);  // u = 0.25: not 0.25, non-uniform
  EXPECT_NEAR(dense.points[500].x(), 0.5, 1e-12);
  for (int n : {1, 7, 10, 20}) {
    const std::vector<Waypoint> w = ResampleByArcLength(dense, n);
    ASSERT_EQ(w.size(), static_cast<std::size_t>(n));
    for (int i = 1; i <= n; ++i) {
      const Waypoint& wp = w[static_cast<std::size_t>(i - 1)];
      EXPECT_NEAR(wp.p.x(), static_cast<double>(i) / n, 1e-4) << "n " << n << " i " << i;
      EXPECT_EQ(wp.p.y(), 0.0);
      EXPECT_EQ(wp.p.z(), 0.0);
      EXPECT_NEAR(wp.d, static_cast<double>(i) / n, 1e-12);
    }
  }
}

TEST(HermiteTest, ParabolaArcLengthMatchesTheClosedForm) {
  // x = 0.5 u, z = 1.28 (u - u^2): z(x) = 2.56 x - 5.12 x^2, 0.32 high and 0.5 long;
  // L = (2.56 sqrt(1 + 2.56^2) + asinh(2.56)) / 10.24
  const HermiteChain hop{{Vec3(0, 0, 0), Vec3(0.5, 0, 0)},
                         {Vec3(0.5, 0, 1.28), Vec3(0.5, 0, -1.28)}};
  const double closed = (2.56 * std::sqrt(1 + 2.56 * 2.56) + std::asinh(2.56)) / 10.24;
  const DenseCurve dense = SampleHermite(hop, 1000);
  EXPECT_NEAR(dense.length(), closed, 2e-6);
  EXPECT_LT(dense.length(), closed);  // a chord polyline is never longer than the curve
  EXPECT_NEAR(SampleHermite(hop, 100000).length(), closed, 1e-9);
  // the apex, at u = 0.5, is 0.32 high (sample 500 of 1001 sits on it)
  EXPECT_NEAR(SampleHermite(hop, 1001).points[500].z(), 0.32, 1e-15);
}

TEST(HermiteTest, ChainSamplesSpreadOverAllSegmentsWithEndsIncluded) {
  const HermiteChain chain{{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0)},
                           {Vec3(1, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}};
  const DenseCurve dense = SampleHermite(chain, 201);
  EXPECT_EQ(dense.points.front(), chain.points.front());
  EXPECT_EQ(dense.points[100], chain.points[1]);  // global u = 1: the joint
  EXPECT_EQ(dense.points.back(), chain.points.back());
  EXPECT_EQ(dense.arc.front(), 0.0);
  EXPECT_THROW(SampleHermite({{Vec3::Zero()}, {Vec3::Zero()}}, 10), std::invalid_argument);
  EXPECT_THROW(SampleHermite({chain.points, {Vec3::Zero()}}, 10), std::invalid_argument);
  EXPECT_THROW(SampleHermite(chain, 1), std::invalid_argument);
}

TEST(ResampleTest, KeepsDStrictlyIncreasingAndEndsAtTheCurvesEnd) {
  const HermiteChain chain{
      {Vec3(0, 0, 0), Vec3(0.25, 0, 0.32), Vec3(0.5, 0, 0), Vec3(0.9, 0, 0)},
      {Vec3(0.25, 0, 0.64), Vec3(0.25, 0, 0), Vec3(0.25, 0, -0.3), Vec3(0.4, 0, 0)}};
  const DenseCurve dense = SampleHermite(chain, 1000);
  for (int n = 1; n <= 40; ++n) {
    const std::vector<Waypoint> w = ResampleByArcLength(dense, n);
    ASSERT_EQ(w.size(), static_cast<std::size_t>(n));
    EXPECT_GT(w.front().d, 0.0);
    for (std::size_t i = 1; i < w.size(); ++i) {
      EXPECT_GT(w[i].d, w[i - 1].d);
      EXPECT_NEAR(w[i].d - w[i - 1].d, dense.length() / n, 1e-12);
    }
    EXPECT_EQ(w.back().p, chain.points.back());
    EXPECT_EQ(w.back().d, dense.length());
  }
  EXPECT_THROW(ResampleByArcLength(dense, 0), std::invalid_argument);
  EXPECT_THROW(ResampleByArcLength(PolylineCurve({Vec3::Zero(), Vec3::Zero()}), 5),
               std::invalid_argument);
}

TEST(PolylineTest, LengthsAreExact) {
  const DenseCurve c = PolylineCurve({Vec3(0, 0, 0), Vec3(3, 4, 0), Vec3(3, 4, 12)});
  ASSERT_EQ(c.arc.size(), 3u);
  EXPECT_EQ(c.arc[0], 0.0);
  EXPECT_EQ(c.arc[1], 5.0);
  EXPECT_EQ(c.arc[2], 17.0);
  const std::vector<Waypoint> w = ResampleByArcLength(c, 34);  // every 0.5 m
  EXPECT_NEAR(w[4].p.x(), 1.5, 1e-12);  // d = 2.5: halfway along the first segment
  EXPECT_NEAR(w[4].p.y(), 2.0, 1e-12);
  EXPECT_TRUE(w[9].p.isApprox(Vec3(3, 4, 0), 1e-12));  // d = 5: the corner
  EXPECT_NEAR(w[15].p.z(), 3.0, 1e-12);                // d = 8
  EXPECT_EQ(w[15].d, 8.0);
  const std::vector<Waypoint> own = WaypointsFromPoints(c);
  ASSERT_EQ(own.size(), 2u);  // the start is dropped
  EXPECT_EQ(own[0].d, 5.0);
  EXPECT_EQ(own[1].d, 17.0);
  EXPECT_EQ(own[1].p, Vec3(3, 4, 12));
}

// ---- orientations ---------------------------------------------------------------------------

TEST(OrientationTest, SignConventions) {
  // pitch +17 deg tips the nose up: the body x axis gets a positive z component
  const Vec3 nose = QuatFromRollPitchYawDeg(0, 17, 0) * Vec3::UnitX();
  EXPECT_NEAR(nose.x(), std::cos(17 * kDeg), 1e-12);
  EXPECT_NEAR(nose.z(), std::sin(17 * kDeg), 1e-12);
  EXPECT_GT(nose.z(), 0.0);
  // roll + = right side down: the body's left (y) axis goes up
  const Vec3 left = QuatFromRollPitchYawDeg(10, 0, 0) * Vec3::UnitY();
  EXPECT_NEAR(left.z(), std::sin(10 * kDeg), 1e-12);
  // yaw + = left: the nose turns toward +y
  const Vec3 heading = QuatFromRollPitchYawDeg(0, 0, 30) * Vec3::UnitX();
  EXPECT_NEAR(heading.x(), std::cos(30 * kDeg), 1e-12);
  EXPECT_NEAR(heading.y(), 0.5, 1e-12);
  // yaw, then pitch, then roll (intrinsic z-y-x)
  const Quat composed = QuatFromRollPitchYawDeg(0, 0, 40) * QuatFromRollPitchYawDeg(0, 25, 0) *
                        QuatFromRollPitchYawDeg(-15, 0, 0);
  EXPECT_NEAR(OrientationDistance(composed, QuatFromRollPitchYawDeg(-15, 25, 40)), 0.0, 1e-12);
  EXPECT_NEAR(QuatFromRollPitchYawDeg(12, -50, 170).norm(), 1.0, 1e-15);
}

TEST(OrientationTest, RollPitchYawRoundTrip) {
  for (double roll : {-170.0, -45.0, 0.0, 10.0, 120.0})
    for (double pitch : {-85.0, -17.0, 0.0, 17.0, 60.0, 89.0})
      for (double yaw : {-179.0, -90.0, 0.0, 33.0, 180.0}) {
        const Vec3 back = RollPitchYawDegFromQuat(QuatFromRollPitchYawDeg(roll, pitch, yaw));
        EXPECT_NEAR(back.x(), roll, 1e-6) << roll << " " << pitch << " " << yaw;
        EXPECT_NEAR(back.y(), pitch, 1e-9);
        // yaw 180 may come back as -180
        EXPECT_NEAR(std::remainder(back.z() - yaw, 360.0), 0.0, 1e-6);
      }
  // at pitch 90 roll and yaw share an axis: roll is reported as 0
  const Vec3 lock = RollPitchYawDegFromQuat(QuatFromRollPitchYawDeg(0, 90, 20));
  EXPECT_NEAR(lock.x(), 0.0, 1e-6);
  EXPECT_NEAR(lock.y(), 90.0, 1e-6);
  EXPECT_NEAR(lock.z(), 20.0, 1e-6);
  // the inverse also accepts an unnormalized quaternion
  const Quat q = QuatFromRollPitchYawDeg(5, 6, 7);
  const Vec3 scaled = RollPitchYawDegFromQuat(Quat(3 * q.w(), 3 * q.x(), 3 * q.y(), 3 * q.z()));
  EXPECT_TRUE(scaled.isApprox(Vec3(5, 6, 7), 1e-9));
}

TEST(OrientationTest, DistanceAtKnownAngles) {
  const Quat id = Quat::Identity();
  const Quat x90(Eigen::AngleAxisd(kPi / 2, Vec3::UnitX()));
  EXPECT_NEAR(OrientationDistance(id, x90), kPi / 2, 1e-12);
  EXPECT_NEAR(OrientationDistance(x90, id), kPi / 2, 1e-12);
  const Quat minus_x90(-x90.w(), -x90.x(), -x90.y(), -x90.z());
  EXPECT_NEAR(OrientationDistance(x90, minus_x90), 0.0, 1e-12);  // q and -q: the same rotation
  EXPECT_NEAR(OrientationDistance(id, Quat(Eigen::AngleAxisd(kPi, Vec3::UnitZ()))), kPi, 1e-12);
  EXPECT_NEAR(
      OrientationDistance(QuatFromRollPitchYawDeg(0, 0, 30), QuatFromRollPitchYawDeg(0, 0, -30)),
      60 * kDeg, 1e-12);
  EXPECT_NEAR(OrientationDistance(id, QuatFromRollPitchYawDeg(0, 17, 0)), 17 * kDeg, 1e-12);
  // 2 acos(|q . q'|) loses digits near 0; the distance does not
  EXPECT_NEAR(OrientationDistance(id, Quat(Eigen::AngleAxisd(1e-7, Vec3::UnitY()))), 1e-7, 1e-15);
  // the paper's formula, at a generic pair
  const Quat a = QuatFromRollPitchYawDeg(10, 20, 30), b = QuatFromRollPitchYawDeg(-40, 5, 100);
  EXPECT_NEAR(OrientationDistance(a, b), 2 * std::acos(std::abs(a.dot(b))), 1e-9);
}

// ---- the shipped stunt files ----------------------------------------------------------------

const std::vector<std::string> kShipped = {
    "stunts/minihop.yaml",        "stunts/minihop_no_ko.yaml",
    "stunts/largehop.yaml",       "stunts/threepointturn.yaml",
    "stunts/variants/threepointturn_wide.yaml", "stunts/driftturn.yaml",
    "stunts/backflip.yaml"};

double MaxZ(const StuntSpec& s) {
  double z = -1e9;
  for (const Vec3& p : s.dense.points) z = std::max(z, p.z());
  return z;
}

TEST(ScaleHeightTest, HeightsScaleWaypointsKeepTheirPlaceAndArcLengthsFollow) {
  const StuntSpec hop = LoadStunt("stunts/minihop.yaml");
  // scale 1 changes nothing
  const StuntSpec same = ScaleStuntHeight(hop, 1.0);
  for (std::size_t i = 0; i < hop.waypoints.size(); ++i) {
    EXPECT_NEAR((same.waypoints[i].p - hop.waypoints[i].p).norm(), 0.0, 1e-12);
    EXPECT_NEAR(same.waypoints[i].d, hop.waypoints[i].d, 1e-12);
  }
  // half height: z halves exactly (same place between the same samples), x and y stay,
  // d_i is the arc length of the flatter curve: shorter, still increasing, last = its length
  const StuntSpec half = ScaleStuntHeight(hop, 0.5);
  ASSERT_EQ(half.waypoints.size(), hop.waypoints.size());
  for (std::size_t i = 0; i < hop.waypoints.size(); ++i) {
    EXPECT_NEAR(half.waypoints[i].p.z(), 0.5 * hop.waypoints[i].p.z(), 1e-12) << i;
    EXPECT_NEAR(half.waypoints[i].p.x(), hop.waypoints[i].p.x(), 1e-12) << i;
    EXPECT_LT(half.waypoints[i].d, hop.waypoints[i].d) << i;
    if (i > 0) {
      EXPECT_GT(half.waypoints[i].d, half.waypoints[i - 1].d) << i;
    }
  }
  EXPECT_NEAR(half.waypoints.back().d, half.dense.length(), 1e-12);
  EXPECT_NEAR(MaxZ(half), 0.5 * MaxZ(hop), 1e-12);
  EXPECT_EQ(half.key_orientations.size(), hop.key_orientations.size());
  EXPECT_EQ(half.key_orientations[0].waypoint, hop.key_orientations[0].waypoint);
  // a flat stunt is unchanged
  const StuntSpec turn = LoadStunt("stunts/threepointturn.yaml");
  const StuntSpec flat = ScaleStuntHeight(turn, 0.3);
  for (std::size_t i = 0; i < turn.waypoints.size(); ++i)
    EXPECT_NEAR(flat.waypoints[i].d, turn.waypoints[i].d, 1e-12);
  EXPECT_THROW(ScaleStuntHeight(hop, 0.0), std::invalid_argument);
}

TEST(ShippedStuntsTest, AllLoadWithTheirKeyFigures) {
  for (const auto& path : kShipped) {
    const StuntSpec s = LoadStunt(path);
    EXPECT_EQ(s.source, path);
    EXPECT_FALSE(s.description.empty()) << path;
    EXPECT_EQ(s.margin, 0.30) << path;
    ASSERT_GE(s.waypoints.size(), 10u) << path;
    EXPECT_LE(s.waypoints.size(), 20u) << path;
    for (std::size_t i = 1; i < s.waypoints.size(); ++i)
      EXPECT_GT(s.waypoints[i].d, s.waypoints[i - 1].d) << path;
    EXPECT_EQ(s.dense.points.front(), Vec3::Zero()) << path;
    EXPECT_EQ(s.waypoints.back().p, s.dense.points.back()) << path;
    EXPECT_FALSE(DescribeStunt(s).empty());
  }

  // MiniHop: drawn 0.5 m high (a 0.25-0.3 m hop within the 0.3 m margin), lands near x = 0.85,
  // pitch +17 before landing (waypoint 11)
  const StuntSpec mini = LoadStunt("stunts/minihop.yaml");
  EXPECT_EQ(mini.name, "MiniHop");
  EXPECT_EQ(mini.waypoints.size(), 16u);
  EXPECT_NEAR(MaxZ(mini), 0.5, 1e-3);
  ASSERT_EQ(mini.key_orientations.size(), 1u);
  const KeyOrientation& ko = mini.key_orientations[0];
  EXPECT_EQ(ko.kind, KeyOrientationKind::kPosition);
  EXPECT_EQ(ko.waypoint, 10);  // waypoint: 11 in the file is 1-based
  EXPECT_NEAR(OrientationDistance(ko.q, QuatFromRollPitchYawDeg(0, 17, 0)), 0.0, 1e-12);
  EXPECT_NEAR(ko.threshold, 25 * kDeg, 1e-12);
  const Vec3 at = mini.waypoints[10].p;
  EXPECT_GT(at.z(), 0.15);  // on the way down: within the margin of it means about to land
  EXPECT_LT(at.z(), 0.35);
  EXPECT_GT(at.x(), 0.55);
  EXPECT_LT(at.x(), 0.85);
  // the top waypoint is not within the margin of a 0.15 m bump below it
  EXPECT_GT((mini.waypoints[7].p - Vec3(mini.waypoints[7].p.x(), 0, 0.15)).norm(), mini.margin);

  // the ablation: the same waypoints, no key orientation
  const StuntSpec no_ko = LoadStunt("stunts/minihop_no_ko.yaml");
  EXPECT_TRUE(no_ko.key_orientations.empty());
  ASSERT_EQ(no_ko.waypoints.size(), mini.waypoints.size());
  for (std::size_t i = 0; i < mini.waypoints.size(); ++i) {
    EXPECT_EQ(no_ko.waypoints[i].p, mini.waypoints[i].p);
    EXPECT_EQ(no_ko.waypoints[i].d, mini.waypoints[i].d);
  }

  // LargeHop: drawn 0.88 m high (a 0.55 m hop within the margin), run-out of 0.5 m after
  // landing at x = 1.1
  const StuntSpec large = LoadStunt("stunts/largehop.yaml");
  EXPECT_NEAR(MaxZ(large), 0.88, 1e-3);
  EXPECT_NEAR(large.waypoints.back().p.x() - 1.1, 0.5, 1e-12);

  // ThreePointTurn: arcs of 1.2 m radius (90, 45 and 45 degrees: 3.77 m, as 15-degree
  // chords) and a 0.6 m run-out, ending turned 180 degrees
  const StuntSpec turn = LoadStunt("stunts/threepointturn.yaml");
  EXPECT_NEAR(turn.length(), 12 * 2 * 1.2 * std::sin(7.5 * kDeg) + 0.6, 2e-3);
  EXPECT_LT((turn.waypoints[5].p - Vec3(1.2, 1.2, 0)).norm(), 0.02);  // the reversal
  ASSERT_EQ(turn.key_orientations.size(), 3u);
  EXPECT_EQ(turn.key_orientations.back().waypoint, 13);
  EXPECT_NEAR(OrientationDistance(turn.key_orientations.back().q,
                                  Quat(Eigen::AngleAxisd(kPi, Vec3::UnitZ()))),
              0.0, 1e-12);

  // the same on 1.5 m arcs, with a run-out of 2 waypoint spacings that puts both
  // reversal points on waypoints (8 and 12 of 18)
  const StuntSpec wide = LoadStunt("stunts/variants/threepointturn_wide.yaml");
  const double spacing = 6 * 2 * 1.5 * std::sin(7.5 * kDeg) / 8;  // leg 1: 6 chords, 8 spacings
  EXPECT_NEAR(wide.length(), 18 * spacing, 2e-3);
  EXPECT_LT((wide.waypoints[7].p - Vec3(1.5, 1.5, 0)).norm(), 2e-3);     // reverse here
  EXPECT_LT((wide.waypoints[11].p - Vec3(1.939, 0.439, 0)).norm(), 2e-3);  // forward again
  ASSERT_EQ(wide.key_orientations.size(), 3u);
  EXPECT_EQ(wide.key_orientations[0].waypoint, 7);
  EXPECT_EQ(wide.key_orientations[1].waypoint, 11);
  EXPECT_EQ(wide.key_orientations[2].waypoint, 17);
  // and with a straight run of 2 spacings into and out of each reversal point, which are
  // waypoints 10 and 18 of 26
  const StuntSpec straight = LoadStunt("stunts/variants/threepointturn_straight.yaml");
  EXPECT_EQ(straight.waypoints.size(), 26u);
  EXPECT_NEAR(straight.length(), 26 * spacing, 3e-3);
  EXPECT_LT((straight.waypoints[9].p - Vec3(1.5, 1.5 + 2 * spacing, 0)).norm(), 2e-3);
  EXPECT_LT((straight.waypoints[11].p - Vec3(1.5, 1.5, 0)).norm(), 2e-3);  // back where the arc ended
  EXPECT_LT((straight.waypoints[17].p - straight.waypoints[15].p).norm() - 2 * spacing, 2e-3);
  ASSERT_EQ(straight.key_orientations.size(), 3u);
  EXPECT_EQ(straight.key_orientations[0].waypoint, 9);
  EXPECT_EQ(straight.key_orientations[1].waypoint, 17);
  EXPECT_EQ(straight.key_orientations[2].waypoint, 25);

  // DriftTurn: ends facing left (+y), yaw +90 where the quarter circle ends and at the end
  const StuntSpec drift = LoadStunt("stunts/driftturn.yaml");
  EXPECT_TRUE(drift.waypoints.back().p.isApprox(Vec3(0.6, 1.0, 0)));
  ASSERT_EQ(drift.key_orientations.size(), 2u);
  EXPECT_EQ(drift.key_orientations[0].waypoint, 8);
  EXPECT_EQ(drift.key_orientations[1].waypoint, 11);
  for (const KeyOrientation& k : drift.key_orientations)
    EXPECT_NEAR(RollPitchYawDegFromQuat(k.q).z(), 90.0, 1e-9);
  EXPECT_NEAR(drift.key_orientations[1].threshold, 15.0 * kPi / 180.0, 1e-12);

  // Backflip: position (pitch 0), sequence 90, 180, 270, position (pitch 0 = 360)
  const StuntSpec flip = LoadStunt("stunts/backflip.yaml");
  ASSERT_EQ(flip.key_orientations.size(), 5u);
  const std::vector<KeyOrientationKind> kinds = {
      KeyOrientationKind::kPosition, KeyOrientationKind::kSequence, KeyOrientationKind::kSequence,
      KeyOrientationKind::kSequence, KeyOrientationKind::kPosition};
  for (std::size_t i = 0; i < kinds.size(); ++i) EXPECT_EQ(flip.key_orientations[i].kind, kinds[i]);
  EXPECT_EQ(flip.key_orientations.front().waypoint, 3);
  EXPECT_EQ(flip.key_orientations.back().waypoint, 15);
  for (int j = 1; j <= 3; ++j) {
    const KeyOrientation& k = flip.key_orientations[static_cast<std::size_t>(j)];
    // nose up by 90 j degrees: the body x axis points along (cos, 0, sin)
    const Vec3 nose = k.q * Vec3::UnitX();
    EXPECT_NEAR(nose.x(), std::cos(90 * j * kDeg), 1e-12);
    EXPECT_NEAR(nose.z(), std::sin(90 * j * kDeg), 1e-12);
    EXPECT_NEAR(k.advance, 25 * kDeg, 1e-12);
    EXPECT_NEAR(k.tolerance, 8 * kDeg, 1e-12);
    EXPECT_EQ(k.rpy_deg.y(), 90.0 * j);  // as written, for display
  }
  EXPECT_NEAR(MaxZ(flip), 0.915, 1e-3);  // backflip.csv: the trajectory optimizer's apex (200 N m)
}

// Runs the umv binary (path from CTest's UMV_BINARY); returns exit code, stdout and stderr.
TEST(GuidelineCliTest, ShippedFilesPassCheck) {
  if (std::getenv("UMV_BINARY") == nullptr) GTEST_SKIP() << "run through ctest";
  std::string args = "guideline check";
  for (const auto& path : kShipped) args += " " + path;
  const umv_test::UmvRun r = umv_test::RunUmv(args);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("stunts/minihop.yaml: ok (16 waypoints, 1.885 m, 1 key orientations)\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("stunts/backflip.yaml: ok (16 waypoints, 4.054 m, 5 key orientations)\n"),
            std::string::npos)
      << r.out;
  for (const auto& path : kShipped) EXPECT_NE(r.out.find(path + ": ok ("), std::string::npos);

  const umv_test::UmvRun show = umv_test::RunUmv("guideline show stunts/minihop.yaml");
  EXPECT_EQ(show.code, 0);
  EXPECT_NE(show.out.find("MiniHop: a small hop"), std::string::npos) << show.out;
  EXPECT_NE(show.out.find("at waypoint 11"), std::string::npos) << show.out;
  EXPECT_NE(show.out.find("pitch 17"), std::string::npos) << show.out;
}

TEST(GuidelineCliTest, MalformedFileExitsWithCodeTwoAndTheError) {
  if (std::getenv("UMV_BINARY") == nullptr) GTEST_SKIP() << "run through ctest";
  const fs::path bad = fs::temp_directory_path() / "umv_guideline_bad.yaml";
  {
    std::ofstream out(bad);
    out << "name: Bad\nguideline:\n  type: polyline\n  points: [[0, 0, 0], [1, 0, 0]]\n"
           "waypoints: 4\nkey_orientations:\n  - {waypoint: 2, pitch_deg: abc}\n";
  }
  const umv_test::UmvRun r = umv_test::RunUmv("guideline check stunts/minihop.yaml " + bad.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "error: " + bad.string() +
                       ": key_orientations[0].pitch_deg: expected a number, got \"abc\"\n");
  EXPECT_NE(r.out.find("stunts/minihop.yaml: ok"), std::string::npos);  // the others go on
  EXPECT_EQ(umv_test::RunUmv("guideline show " + bad.string()).code, 2);
  EXPECT_EQ(umv_test::RunUmv("guideline check /nonexistent/stunt.yaml").code, 2);
  EXPECT_EQ(umv_test::RunUmv("guideline check").code, 2);  // FILE is required
  fs::remove(bad);
}

// ---- malformed stunt files ------------------------------------------------------------------

// a valid file: the tests below add to it or replace one of its lines
const std::string kHead = "name: T\n";
const std::string kHermite =
    "guideline:\n"
    "  type: hermite\n"
    "  points: [[0, 0, 0], [0.5, 0, 0.3], [1, 0, 0]]\n"
    "  tangents: [[0.5, 0, 0.6], [0.5, 0, 0], [0.5, 0, -0.6]]\n";
const std::string kWaypoints = "waypoints: 10\n";
const std::string kValid = kHead + kHermite + kWaypoints;

std::string ErrorOf(const std::string& yaml, const std::string& base_dir = ".") {
  try {
    ParseStunt(yaml, "bad.yaml", base_dir);
  } catch (const StuntError& e) {
    return e.what();
  }
  return "";
}

std::string WithKo(const std::string& list) { return kValid + "key_orientations:\n" + list; }

std::string Polyline(const std::string& points) {
  return kHead + "guideline:\n  type: polyline\n  points: " + points + "\n" + kWaypoints;
}

TEST(StuntFileTest, ValidVariantsParse) {
  const StuntSpec s = ParseStunt(kValid, "ok.yaml", ".");
  EXPECT_EQ(s.name, "T");
  EXPECT_EQ(s.source, "ok.yaml");
  EXPECT_EQ(s.waypoints.size(), 10u);
  EXPECT_EQ(s.margin, 0.30);  // the default
  EXPECT_EQ(s.dense.points.size(), 1000u);
  EXPECT_TRUE(s.key_orientations.empty());

  // a quaternion is the same as its angles; defaults of threshold, advance, tolerance
  const StuntSpec k =
      ParseStunt(WithKo("  - {waypoint: 2, quaternion: [0.9890159, 0, -0.1478094, 0]}\n"
                        "  - sequence: [{pitch_deg: 90}, {quaternion: [0, 0, -2, 0]}]\n"
                        "  - {waypoint: 10, roll_deg: 5, yaw_deg: -20}\n"),
                 "ok.yaml", ".");
  ASSERT_EQ(k.key_orientations.size(), 4u);
  EXPECT_NEAR(OrientationDistance(k.key_orientations[0].q, QuatFromRollPitchYawDeg(0, 17, 0)), 0.0,
              1e-6);
  EXPECT_NEAR(k.key_orientations[0].q.norm(), 1.0, 1e-15);
  EXPECT_NEAR(k.key_orientations[0].threshold, 30 * kDeg, 1e-12);
  EXPECT_EQ(k.key_orientations[1].kind, KeyOrientationKind::kSequence);
  EXPECT_NEAR(k.key_orientations[1].advance, 20 * kDeg, 1e-12);
  EXPECT_NEAR(k.key_orientations[1].tolerance, 6 * kDeg, 1e-12);
  EXPECT_NEAR(OrientationDistance(k.key_orientations[2].q, QuatFromRollPitchYawDeg(0, 180, 0)), 0.0,
              1e-12);  // normalized
  EXPECT_EQ(k.key_orientations[3].waypoint, 9);
  EXPECT_EQ(k.key_orientations[3].rpy_deg, Vec3(5, 0, -20));

  // a polyline and inline points: exact lengths
  const StuntSpec poly = ParseStunt(Polyline("[[0, 0, 0], [3, 4, 0]]"), "ok.yaml", ".");
  EXPECT_EQ(poly.length(), 5.0);
  EXPECT_NEAR(poly.waypoints[0].d, 0.5, 1e-15);
  const StuntSpec pts =
      ParseStunt(kHead +
                     "guideline:\n  type: points\n  points: [[0, 0, 0], [1, 0, 0], [1, 1, 0]]\n"
                     "  resample: false\nmargin: 0.2\n",
                 "ok.yaml", ".");
  ASSERT_EQ(pts.waypoints.size(), 2u);
  EXPECT_EQ(pts.waypoints[1].p, Vec3(1, 1, 0));
  EXPECT_EQ(pts.waypoints[1].d, 2.0);
  EXPECT_EQ(pts.margin, 0.2);
}

// ---- passes the actor cannot tell apart -------------------------------------------------------

// a stunt whose waypoints are `points` after the first (type: points, resample: false)
StuntSpec FromWaypoints(const std::string& points) {
  return ParseStunt(
      kHead + "guideline:\n  type: points\n  resample: false\n  points: " + points + "\n",
      "alias.yaml", ".");
}

TEST(LineAliasTest, ASecondPassTheSameWayThatLeavesDifferentlyIsFlagged) {
  // a square, then along its first side again 2 cm aside, then off the other way: waypoints
  // 1 (1, 0) and 5 (1, 0.02) are both entered going +x; from 1 the line goes +y, from 5 -y
  const std::vector<LineAlias> a = FindLineAliases(FromWaypoints(
      "[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0.02, 0], [1, 0.02, 0], [1, -1, 0]]"));
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].first, 0);
  EXPECT_EQ(a[0].second, 4);
  EXPECT_NEAR(a[0].distance, 0.02, 1e-12);
  EXPECT_NEAR(a[0].entry_deg, 0.0, 1e-9);
  EXPECT_NEAR(a[0].split_deg, 180.0, 1e-9);

  // the same second pass ridden the other way (-x, as when backing up) is not flagged
  EXPECT_TRUE(FindLineAliases(FromWaypoints("[[0, 0, 0], [1, 0, 0], [1, 1, 0], [2, 1, 0], "
                                            "[2, 0.02, 0], [1, 0.02, 0], [1, -1, 0]]"))
                  .empty());
  // nor one that goes on the same way (a second lap)
  EXPECT_TRUE(FindLineAliases(FromWaypoints("[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], "
                                            "[0, 0.02, 0], [1, 0.02, 0], [1, 1.02, 0]]"))
                  .empty());
}

TEST(LineAliasTest, TheKTurnsSharedLegIsFlaggedAndTheOtherLinesAreNot) {
  // threepointturn_k.yaml: waypoint 8 (1.500, 1.499), entered from 7 (1.462, 1.208), runs
  // straight on to the reversal point 10; waypoint 16 (1.500, 1.500), entered from 15
  // (1.500, 1.207), turns left. Entry atan(0.038 / 0.291) = 7.4 deg; the third segment
  // goes -y from 10 and along (-0.135, 0.259) from 18: 180 - atan(0.135 / 0.259) = 152.5 deg.
  const std::vector<LineAlias> k = FindLineAliases(LoadStunt("stunts/variants/threepointturn_k.yaml"));
  ASSERT_EQ(k.size(), 2u);
  EXPECT_EQ(k[0].first, 7);
  EXPECT_EQ(k[0].second, 15);
  EXPECT_NEAR(k[0].distance, 0.001, 5e-4);
  EXPECT_NEAR(k[0].entry_deg, 7.4, 0.3);
  EXPECT_NEAR(k[0].split_deg, 152.5, 0.5);
  EXPECT_EQ(k[1].first, 8);  // waypoints 9 (1.500, 1.793) and 17 (1.462, 1.791)
  EXPECT_EQ(k[1].second, 16);
  EXPECT_NEAR(k[1].distance, 0.038, 1e-3);

  for (const auto& path : kShipped) EXPECT_TRUE(FindLineAliases(LoadStunt(path)).empty()) << path;
  for (const char* path : {"stunts/threepointturn_k_apart.yaml", "stunts/variants/threepointturn_keys.yaml",
                           "stunts/variants/threepointturn_straight.yaml"})
    EXPECT_TRUE(FindLineAliases(LoadStunt(path)).empty()) << path;
}

TEST(GuidelineCliTest, CheckWarnsOfPassesTheActorCannotTellApart) {
  if (std::getenv("UMV_BINARY") == nullptr) GTEST_SKIP() << "run through ctest";
  const umv_test::UmvRun r = umv_test::RunUmv("guideline check stunts/variants/threepointturn_k.yaml");
  EXPECT_EQ(r.code, 0) << r.err;  // a warning, not an error
  EXPECT_NE(r.out.find("stunts/variants/threepointturn_k.yaml: ok (26 waypoints"), std::string::npos);
  EXPECT_NE(r.err.find("warning: stunts/variants/threepointturn_k.yaml: waypoints 8 and 16 are 0.001 m "
                       "apart and the line enters both the same way (7 degrees apart), then "
                       "goes on differently (153 degrees apart"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("waypoints 9 and 17"), std::string::npos) << r.err;
}

class PointFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("umv_guideline_points_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
  }
  std::string Stunt(const std::string& file, const std::string& rest = kWaypoints) const {
    return kHead + "guideline:\n  type: points\n  file: " + file + "\n" + rest;
  }
  fs::path dir_;
};

TEST_F(PointFileTest, CsvAndYamlFilesRelativeToTheStuntFile) {
  Write("flip.csv", "# from the optimizer\nx, y, z\n0, 0, 0\n0.5, 0, 0.5\n\n1, 0, 0\n");
  Write("flip.yaml", "- [0, 0, 0]\n- [0.5, 0, 0.5]\n- [1, 0, 0]\n");
  Write("stunt.yaml", Stunt("flip.csv", "  resample: false\n"));
  const StuntSpec own = LoadStunt((dir_ / "stunt.yaml").string());
  ASSERT_EQ(own.waypoints.size(), 2u);
  EXPECT_EQ(own.waypoints[0].p, Vec3(0.5, 0, 0.5));
  EXPECT_NEAR(own.length(), std::sqrt(2.0), 1e-15);
  const StuntSpec resampled = ParseStunt(Stunt("flip.yaml"), "s.yaml", dir_.string());
  ASSERT_EQ(resampled.waypoints.size(), 10u);
  EXPECT_NEAR(resampled.waypoints[4].p.x(), 0.5, 1e-12);
  EXPECT_NEAR(resampled.waypoints[4].p.z(), 0.5, 1e-12);
}

TEST_F(PointFileTest, BadFilesNameTheLine) {
  const std::string d = dir_.string();
  Write("header.csv", "a,b,c\n0,0,0\n1,0,0\n");
  EXPECT_EQ(ErrorOf(Stunt("header.csv"), d),
            "bad.yaml: guideline.file (header.csv line 1): the first line must be the header "
            "x,y,z, got \"a,b,c\"");
  Write("row.csv", "x,y,z\n0,0,0\n1,0\n");
  EXPECT_EQ(ErrorOf(Stunt("row.csv"), d),
            "bad.yaml: guideline.file (row.csv line 3): expected 3 numbers x,y,z [m], got "
            "\"1,0\"");
  Write("nan.csv", "x,y,z\n0,0,0\n1,nan,0\n");
  EXPECT_EQ(ErrorOf(Stunt("nan.csv"), d),
            "bad.yaml: guideline.file (nan.csv line 3): must be finite numbers, got \"1,nan,0\"");
  Write("repeat.csv", "x,y,z\n0,0,0\n1,0,0\n1,0,0\n");
  EXPECT_EQ(ErrorOf(Stunt("repeat.csv"), d),
            "bad.yaml: guideline.file (repeat.csv line 4): repeats the point before it ([1, 0, "
            "0]); remove one of the two");
  Write("offset.yaml", "- [1, 0, 0]\n- [2, 0, 0]\n");
  EXPECT_NE(ErrorOf(Stunt("offset.yaml"), d)
                .find("bad.yaml: guideline.file (offset.yaml)[0]: the first point must be"),
            std::string::npos);
  Write("empty.csv", "");
  EXPECT_EQ(ErrorOf(Stunt("empty.csv"), d),
            "bad.yaml: guideline.file: empty.csv is empty; it needs the header x,y,z and the "
            "points");
  Write("few.csv", "x,y,z\n0,0,0\n1,0,0\n");
  EXPECT_NE(ErrorOf(Stunt("few.csv", "  resample: false\n"), d)
                .find("guideline.file (few.csv): 1 points after the first would be the "
                      "waypoints; give 2 to 200 or set resample: true"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Stunt("few.csv", "  resample: false\n" + kWaypoints), d)
                .find("bad.yaml: waypoints: not used with resample: false"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Stunt("missing.csv"), d).find("bad.yaml: guideline.file: "), std::string::npos);
  EXPECT_NE(ErrorOf(Stunt("missing.csv"), d).find("cannot open the point-list file"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Stunt("flip.txt"), d).find("unknown point-list format \"flip.txt\""),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(kHead + "guideline:\n  type: points\n  file: a.csv\n  points: []\n" + kWaypoints)
          .find("bad.yaml: guideline: give either points: [...] or file: NAME.csv"),
      std::string::npos);
}

TEST(StuntFileTest, MalformedFilesGiveTheirExactErrors) {
  ASSERT_EQ(ErrorOf(kValid), "");

  // unknown keys anywhere
  EXPECT_EQ(ErrorOf(kValid + "margn: 0.3\n"),
            "bad.yaml: margn: unknown key (known keys at the top level: name, description, "
            "guideline, waypoints, margin, key_orientations)");
  EXPECT_EQ(ErrorOf(kHead + kHermite + "  sample: 500\n" + kWaypoints),
            "bad.yaml: guideline.sample: unknown key (known keys for type hermite: type, "
            "points, tangents, samples)");
  EXPECT_EQ(ErrorOf(WithKo("  - {waypoint: 2, pitch: 17}\n")),
            "bad.yaml: key_orientations[0].pitch: unknown key (known keys for a position-based "
            "key orientation: waypoint, roll_deg, pitch_deg, yaw_deg, quaternion, "
            "threshold_deg)");
  EXPECT_EQ(ErrorOf(WithKo("  - {waypoint: 1, pitch_deg: 0}\n"
                           "  - sequence: [{pitch_deg: 90, threshold_deg: 5}]\n"
                           "  - {waypoint: 2, pitch_deg: 0}\n")),
            "bad.yaml: key_orientations[1].sequence[0].threshold_deg: unknown key (known keys "
            "in a sequence: roll_deg, pitch_deg, yaw_deg, quaternion)");
  EXPECT_NE(ErrorOf(WithKo("  - {waypoint: 1, pitch_deg: 0}\n"
                           "  - {sequence: [{pitch_deg: 90}], threshold_deg: 5}\n"
                           "  - {waypoint: 2, pitch_deg: 0}\n"))
                .find("key_orientations[1].threshold_deg: unknown key (known keys for a "
                      "sequence: sequence, advance_deg, tolerance_deg)"),
            std::string::npos);
  EXPECT_EQ(ErrorOf(kValid + "waypoints: 12\n"),
            "bad.yaml: waypoints: duplicate key; keep only one");

  // non-finite and non-numeric numbers
  EXPECT_EQ(ErrorOf(WithKo("  - {waypoint: 7, pitch_deg: abc}\n")),
            "bad.yaml: key_orientations[0].pitch_deg: expected a number, got \"abc\"");
  EXPECT_EQ(ErrorOf(kHead + "guideline:\n  type: polyline\n  points: [[0, 0, 0], [1, 0, .nan]]\n" +
                    kWaypoints),
            "bad.yaml: guideline.points[1][2]: must be a finite number, got .nan");
  EXPECT_EQ(ErrorOf(kValid + "margin: .inf\n"),
            "bad.yaml: margin: must be a finite number, got .inf");
  EXPECT_EQ(ErrorOf(WithKo("  - {waypoint: 2, yaw_deg: -.inf}\n")),
            "bad.yaml: key_orientations[0].yaw_deg: must be a finite number, got -.inf");
  EXPECT_EQ(ErrorOf(Polyline("[[0, 0, 0], [1, 0]]")),
            "bad.yaml: guideline.points[1]: expected [x, y, z] (3 numbers), got a list of 2");

  // guideline points
  EXPECT_EQ(ErrorOf(Polyline("[[0, 0, 0]]")),
            "bad.yaml: guideline.points: needs at least 2 points (the first is the trigger "
            "point [0, 0, 0]), got 1");
  EXPECT_EQ(ErrorOf(kHead +
                    "guideline:\n  type: hermite\n  points: [[0, 0, 0], [1, 0, 0]]\n"
                    "  tangents: [[1, 0, 0], [1, 0, 0], [1, 0, 0]]\n" +
                    kWaypoints),
            "bad.yaml: guideline.tangents: 3 tangents for 2 points; give one tangent per point");
  EXPECT_EQ(ErrorOf(kHead + "guideline:\n  type: hermite\n  points: [[0, 0, 0], [1, 0, 0]]\n" +
                    kWaypoints),
            "bad.yaml: guideline.tangents: missing; give one tangent [dx, dy, dz] per point");
  EXPECT_EQ(ErrorOf(Polyline("[[0, 0, 0], [0, 0, 0], [0, 0, 0]]")),
            "bad.yaml: guideline.points: the guideline has zero length (every point is [0, 0, "
            "0]); add points away from the trigger point");
  EXPECT_EQ(ErrorOf(Polyline("[[0, 0, 0], [0.35, 0, 0.32], [0.35, 0, 0.32], [1, 0, 0]]")),
            "bad.yaml: guideline.points[2]: repeats the point before it ([0.35, 0, 0.32]); "
            "remove one of the two");
  EXPECT_EQ(ErrorOf(Polyline("[[0.1, 0, 0], [1, 0, 0]]")),
            "bad.yaml: guideline.points[0]: the first point must be [0, 0, 0] (the guideline "
            "starts where the stunt is triggered), got [0.1, 0, 0]; subtract it from every "
            "point");
  EXPECT_NE(
      ErrorOf(kHead + "guideline:\n  type: spline\n  points: [[0, 0, 0], [1, 0, 0]]\n" + kWaypoints)
          .find("bad.yaml: guideline.type: unknown type \"spline\"; give hermite, "
                "polyline or points"),
      std::string::npos);
  EXPECT_NE(ErrorOf(kHead + kWaypoints).find("bad.yaml: guideline: missing"), std::string::npos);
  EXPECT_NE(ErrorOf(kHead + kHermite + "  samples: 10\n" + kWaypoints)
                .find("bad.yaml: guideline.samples: 10 is out of range [100, 100000]"),
            std::string::npos);

  // margin and waypoint count
  EXPECT_EQ(ErrorOf(kValid + "margin: 0\n"),
            "bad.yaml: margin: must be > 0 and at most 10 [m] (a waypoint counts as reached "
            "within this distance), got 0; 0.3 is the usual value");
  EXPECT_NE(ErrorOf(kValid + "margin: -0.1\n").find("bad.yaml: margin: must be > 0 and at most"),
            std::string::npos);
  EXPECT_NE(ErrorOf(kValid + "margin: 11\n").find("bad.yaml: margin: must be > 0 and at most"),
            std::string::npos);
  // huge numbers would make the line's length inf: refused where they stand
  EXPECT_EQ(ErrorOf(kValid + "margin: 1e308\n"),
            "bad.yaml: margin: 1e+308 is out of range [-1e4, 1e4]");
  EXPECT_EQ(ErrorOf(kHead + "guideline:\n  type: polyline\n  points: [[0, 0, 0], [1e308, 0, 0]]\n" +
                    kWaypoints),
            "bad.yaml: guideline.points[1][0]: 1e+308 is out of range [-1e4, 1e4]");
  EXPECT_EQ(ErrorOf(kHead + kHermite + "waypoints: 1\n"),
            "bad.yaml: waypoints: 1 is out of range [2, 200] (10-20 is typical)");
  EXPECT_NE(ErrorOf(kHead + kHermite + "waypoints: 201\n")
                .find("bad.yaml: waypoints: 201 is out of range [2, 200]"),
            std::string::npos);
  EXPECT_EQ(ErrorOf(kHead + kHermite + "waypoints: 12.5\n"),
            "bad.yaml: waypoints: expected a whole number, got \"12.5\"");
  EXPECT_NE(ErrorOf(kHead + kHermite).find("bad.yaml: waypoints: missing; add e.g. waypoints: 12"),
            std::string::npos);

  // quaternions
  EXPECT_EQ(ErrorOf(WithKo("  - {waypoint: 2, quaternion: [0, 0, 0, 0]}\n")),
            "bad.yaml: key_orientations[0].quaternion: has zero norm; give a rotation [w, x, y, "
            "z] ([1, 0, 0, 0] is upright, facing the heading at the trigger)");
  EXPECT_NE(ErrorOf(WithKo("  - {waypoint: 2, quaternion: [1, 0, 0]}\n"))
                .find("key_orientations[0].quaternion: expected [w, x, y, z] (4 numbers), got a "
                      "list of 3"),
            std::string::npos);
  EXPECT_NE(ErrorOf(WithKo("  - {waypoint: 2, pitch_deg: 3, quaternion: [1, 0, 0, 0]}\n"))
                .find("key_orientations[0]: give either quaternion or roll_deg/pitch_deg/yaw_deg"),
            std::string::npos);
  EXPECT_NE(ErrorOf(WithKo("  - {waypoint: 2}\n"))
                .find("key_orientations[0]: needs a target orientation"),
            std::string::npos);

  // waypoint indices (1-based)
  EXPECT_EQ(ErrorOf(WithKo("  - {waypoint: 11, pitch_deg: 17}\n")),
            "bad.yaml: key_orientations[0].waypoint: 11 is out of range [1, 10] (waypoint 1 is "
            "the first after the trigger point, waypoint 10 the last)");
  EXPECT_NE(ErrorOf(WithKo("  - {waypoint: 0, pitch_deg: 17}\n"))
                .find("key_orientations[0].waypoint: 0 is out of range [1, 10]"),
            std::string::npos);
  EXPECT_NE(ErrorOf(WithKo("  - {waypoint: 5, pitch_deg: 17}\n  - {waypoint: 5, yaw_deg: 1}\n"))
                .find("key_orientations[1].waypoint: 5 must come after waypoint 5 of "
                      "key_orientations[0]"),
            std::string::npos);

  // thresholds
  EXPECT_EQ(ErrorOf(WithKo("  - {waypoint: 2, pitch_deg: 17, threshold_deg: 0}\n")),
            "bad.yaml: key_orientations[0].threshold_deg: must be > 0 and at most 180 [deg] (the "
            "episode ends when the angle to the target exceeds this), got 0");
  EXPECT_NE(ErrorOf(WithKo("  - {waypoint: 2, pitch_deg: 17, threshold_deg: -5}\n"))
                .find("threshold_deg: must be > 0"),
            std::string::npos);
  const std::string seq_with = "  - {waypoint: 1, pitch_deg: 0}\n  - sequence: [{pitch_deg: 90}]\n";
  EXPECT_NE(ErrorOf(WithKo(seq_with + "    advance_deg: 0\n  - {waypoint: 2, pitch_deg: 0}\n"))
                .find("bad.yaml: key_orientations[1].advance_deg: must be > 0"),
            std::string::npos);
  EXPECT_NE(ErrorOf(WithKo(seq_with + "    tolerance_deg: -1\n  - {waypoint: 2, pitch_deg: 0}\n"))
                .find("bad.yaml: key_orientations[1].tolerance_deg: must be > 0"),
            std::string::npos);

  // sequences bracketed by position-based key orientations
  EXPECT_EQ(ErrorOf(WithKo("  - sequence: [{pitch_deg: 90}]\n  - {waypoint: 2, pitch_deg: 0}\n")),
            "bad.yaml: key_orientations[0]: a sequence must come after a position-based key "
            "orientation; add one before it, e.g. {waypoint: 1, pitch_deg: 0}");
  EXPECT_EQ(ErrorOf(WithKo(seq_with)),
            "bad.yaml: key_orientations[1]: a sequence must be followed by a position-based key "
            "orientation; add one after it, e.g. {waypoint: 10, pitch_deg: 0}");
  EXPECT_NE(ErrorOf(WithKo(seq_with + "  - sequence: [{pitch_deg: 180}]\n"
                                      "  - {waypoint: 2, pitch_deg: 0}\n"))
                .find("key_orientations[1]: a sequence must be followed by a position-based"),
            std::string::npos);
  EXPECT_NE(ErrorOf(WithKo("  - {waypoint: 1, pitch_deg: 0}\n  - sequence: []\n"
                           "  - {waypoint: 2, pitch_deg: 0}\n"))
                .find("key_orientations[1].sequence: expected a list of orientations"),
            std::string::npos);
  EXPECT_NE(ErrorOf(WithKo("  - {waypoint: 1, sequence: [{pitch_deg: 90}]}\n"))
                .find("key_orientations[0]: give either waypoint (position-based) or sequence"),
            std::string::npos);

  // the file as a whole
  EXPECT_NE(ErrorOf("name: T\nguideline: {type: hermite\n").find("bad.yaml: not valid YAML (line"),
            std::string::npos);
  EXPECT_NE(ErrorOf("- 1\n").find("bad.yaml: expected a map of fields"), std::string::npos);
  EXPECT_NE(ErrorOf("").find("bad.yaml: the file is empty"), std::string::npos);
  EXPECT_NE(ErrorOf(kHermite + kWaypoints).find("bad.yaml: name: missing"), std::string::npos);
  EXPECT_EQ(ErrorOf("name: Mini Hop\n" + kHermite + kWaypoints),
            "bad.yaml: name: must be one word of letters, digits, '_' or '-' (e.g. MiniHop), got "
            "\"Mini Hop\"");
  EXPECT_NE(ErrorOf(kValid + "key_orientations: {waypoint: 1}\n")
                .find("bad.yaml: key_orientations: expected a list"),
            std::string::npos);
  EXPECT_THROW(LoadStunt("/nonexistent/stunt.yaml"), StuntError);
}

}  // namespace
}  // namespace rl
