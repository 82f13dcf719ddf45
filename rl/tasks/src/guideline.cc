// Guidelines (Hermite chains, polylines, point lists), arc-length resampling, orientation
// conventions and height scaling; the stunt-file reader (and DescribeStunt) is stunt_file.cc.
#include "rl/guideline.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace rl {
namespace {

// moves j forward (from 1) until arc[j - 1] <= d <= arc[j] and returns d's fraction of that
// sample interval, for the callers' walks along increasing arc lengths
double AdvanceToArc(const DenseCurve& c, double d, std::size_t& j) {
  while (j + 1 < c.arc.size() && c.arc[j] < d) ++j;
  const double seg = c.arc[j] - c.arc[j - 1];
  return seg > 0.0 ? std::clamp((d - c.arc[j - 1]) / seg, 0.0, 1.0) : 1.0;
}

}  // namespace

Vec3 HermitePoint(const Vec3& x0, const Vec3& m0, const Vec3& x1, const Vec3& m1, double u) {
  const double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * x0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * x1 +
         (u3 - u2) * m1;
}

DenseCurve SampleHermite(const HermiteChain& chain, int samples) {
  if (chain.points.size() < 2)
    throw std::invalid_argument("SampleHermite: needs at least 2 points");
  if (chain.tangents.size() != chain.points.size())
    throw std::invalid_argument("SampleHermite: one tangent per point");
  if (samples < 2) throw std::invalid_argument("SampleHermite: samples must be >= 2");
  const std::size_t segments = chain.points.size() - 1;
  DenseCurve c;
  c.points.reserve(static_cast<std::size_t>(samples));
  c.arc.reserve(static_cast<std::size_t>(samples));
  for (int i = 0; i < samples; ++i) {
    // global parameter t in [0, segments]: segment k, local u
    const double t = static_cast<double>(segments) * i / (samples - 1);
    const std::size_t k = std::min(static_cast<std::size_t>(t), segments - 1);
    const double u = t - static_cast<double>(k);
    const Vec3 p = HermitePoint(chain.points[k], chain.tangents[k], chain.points[k + 1],
                                chain.tangents[k + 1], u);
    c.arc.push_back(c.points.empty() ? 0.0 : c.arc.back() + (p - c.points.back()).norm());
    c.points.push_back(p);
  }
  return c;
}

DenseCurve PolylineCurve(const std::vector<Vec3>& points) {
  DenseCurve c;
  c.points = points;
  for (std::size_t i = 0; i < points.size(); ++i)
    c.arc.push_back(i == 0 ? 0.0 : c.arc.back() + (points[i] - points[i - 1]).norm());
  return c;
}

std::vector<Waypoint> ResampleByArcLength(const DenseCurve& curve, int n) {
  if (n < 1) throw std::invalid_argument("ResampleByArcLength: n must be >= 1");
  if (curve.points.size() != curve.arc.size() || curve.points.size() < 2 || !(curve.length() > 0.0))
    throw std::invalid_argument("ResampleByArcLength: the curve has zero length");
  const double length = curve.length();
  std::vector<Waypoint> out;
  out.reserve(static_cast<std::size_t>(n));
  std::size_t j = 1;
  for (int i = 1; i < n; ++i) {
    const double d = length * i / n;
    const double f = AdvanceToArc(curve, d, j);
    out.push_back({curve.points[j - 1] + f * (curve.points[j] - curve.points[j - 1]), d});
  }
  out.push_back({curve.points.back(), length});
  return out;
}

std::vector<Waypoint> WaypointsFromPoints(const DenseCurve& curve) {
  std::vector<Waypoint> out;
  for (std::size_t i = 1; i < curve.points.size() && i < curve.arc.size(); ++i)
    out.push_back({curve.points[i], curve.arc[i]});
  return out;
}

Quat QuatFromRollPitchYawDeg(double roll_deg, double pitch_deg, double yaw_deg) {
  // pitch + = nose up is a rotation about -y
  return (Eigen::AngleAxisd(yaw_deg * kDegToRad, Vec3::UnitZ()) *
          Eigen::AngleAxisd(pitch_deg * kDegToRad, -Vec3::UnitY()) *
          Eigen::AngleAxisd(roll_deg * kDegToRad, Vec3::UnitX()))
      .normalized();
}

Vec3 RollPitchYawDegFromQuat(const Quat& q) {
  // R = Rz(yaw) R_{-y}(pitch) Rx(roll): R20 = sin pitch, R21 = cos pitch sin roll, ...
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  const double pitch = std::asin(std::clamp(r(2, 0), -1.0, 1.0));
  double roll = 0.0, yaw = 0.0;
  if (std::hypot(r(2, 1), r(2, 2)) < 1e-9) {
    yaw = std::atan2(-r(0, 1), r(1, 1));  // pitch +-90: roll and yaw share an axis, roll = 0
  } else {
    roll = std::atan2(r(2, 1), r(2, 2));
    yaw = std::atan2(r(1, 0), r(0, 0));
  }
  return Vec3(roll, pitch, yaw) * kRadToDeg;
}

double OrientationDistance(const Quat& a, const Quat& b) {
  // 2 acos(|a . b|), computed as 2 atan2(|v|, |w|) of a^-1 b: accurate near 0 too
  const Quat r = a.normalized().conjugate() * b.normalized();
  return 2.0 * std::atan2(r.vec().norm(), std::abs(r.w()));
}

StuntSpec ScaleStuntHeight(const StuntSpec& stunt, double scale) {
  if (!(scale > 0.0)) throw std::invalid_argument("ScaleStuntHeight: scale must be > 0");
  StuntSpec out = stunt;
  const DenseCurve& c = stunt.dense;
  if (c.points.size() < 2 || c.points.size() != c.arc.size())
    throw std::invalid_argument("ScaleStuntHeight: stunt '" + stunt.name + "' has no dense curve");
  for (Vec3& p : out.dense.points) p.z() *= scale;
  out.dense.arc = PolylineCurve(out.dense.points).arc;
  std::size_t j = 1;  // on the original curve
  for (Waypoint& w : out.waypoints) {
    const double f = AdvanceToArc(c, w.d, j);
    const DenseCurve& n = out.dense;
    w.p = n.points[j - 1] + f * (n.points[j] - n.points[j - 1]);
    w.d = n.arc[j - 1] + f * (n.arc[j] - n.arc[j - 1]);
  }
  return out;
}

std::vector<LineAlias> FindLineAliases(const StuntSpec& stunt, double entry_max_deg,
                                       double split_min_deg, int lookahead) {
  const std::vector<Waypoint>& w = stunt.waypoints;
  const int n = static_cast<int>(w.size());
  const auto at = [&](int i) -> Vec3 { return i < 0 ? Vec3::Zero() : w[i].p; };
  const auto angle_deg = [](const Vec3& a, const Vec3& b) {
    const double norms = a.norm() * b.norm();
    return norms < 1e-12 ? 0.0 : std::acos(std::clamp(a.dot(b) / norms, -1.0, 1.0)) * kRadToDeg;
  };
  std::vector<LineAlias> out;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const double distance = (w[i].p - w[j].p).norm();
      if (w[j].d - w[i].d <= 2.0 * stunt.margin || distance >= 0.5 * stunt.margin) continue;
      const double entry = angle_deg(w[i].p - at(i - 1), w[j].p - at(j - 1));
      if (entry > entry_max_deg) continue;
      double split = 0.0;
      for (int k = 0; k < lookahead && j + k + 1 < n; ++k)
        split = std::max(split, angle_deg(at(i + k + 1) - at(i + k), at(j + k + 1) - at(j + k)));
      if (split >= split_min_deg) out.push_back({i, j, distance, entry, split});
    }
  }
  return out;
}

}  // namespace rl
