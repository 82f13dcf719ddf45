// Guidelines and key orientations (the paper's "line" and "key-orientations"), and the
// stunt file format (stunts/*.yaml) that defines them. Robot-agnostic: points are base
// positions in the trigger frame (origin at the base when the stunt is triggered, x along
// the base's heading at the trigger, z up), orientations are base orientations in that frame.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <numbers>
#include <string>
#include <vector>

#include "common/fields.h"

namespace rl {

inline constexpr double kDegToRad = std::numbers::pi / 180.0;
inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

/// A bad stunt file; what() names the file, the field and the fix.
using StuntError = common::ConfigError;

/// One waypoint: position p_i in the trigger frame [m] and d_i, the guideline's arc length
/// from the trigger point up to p_i [m].
struct Waypoint {
  Vec3 p = Vec3::Zero();
  double d = 0.0;
};

/// A chain of cubic Hermite segments: segment k runs from points[k] to points[k+1] with
/// tangents tangents[k] and tangents[k+1] (p(u) of the paper, u in [0, 1]).
struct HermiteChain {
  std::vector<Vec3> points;
  std::vector<Vec3> tangents;
};

/// A densely sampled curve: points and their cumulative arc length (arc[0] = 0).
struct DenseCurve {
  std::vector<Vec3> points;
  std::vector<double> arc;
  double length() const { return arc.empty() ? 0.0 : arc.back(); }
};

/// Point on one Hermite segment at u in [0, 1].
Vec3 HermitePoint(const Vec3& x0, const Vec3& m0, const Vec3& x1, const Vec3& m1, double u);
/// `samples` points spread evenly in u over the whole chain (ends included), with their
/// polyline arc length. Throws std::invalid_argument on fewer than 2 points, a tangent
/// count that differs from the point count, or samples < 2.
DenseCurve SampleHermite(const HermiteChain& chain, int samples);
/// A polyline through `points` (its arc length is exact at the vertices).
DenseCurve PolylineCurve(const std::vector<Vec3>& points);
/// `n` waypoints equally spaced in arc length after the start: waypoint i (1-based) lies at
/// d_i = i L / n, so the last one is the curve's end; positions are interpolated linearly
/// between dense samples. Throws std::invalid_argument when n < 1 or the length is 0.
std::vector<Waypoint> ResampleByArcLength(const DenseCurve& curve, int n);
/// The curve's own points as waypoints (for point lists that are not resampled); the start
/// point, at d = 0, is dropped.
std::vector<Waypoint> WaypointsFromPoints(const DenseCurve& curve);

/// Kind of a key orientation.
enum class KeyOrientationKind {
  kPosition,  ///< (p_i, q_i): checked when waypoint p_i is reached
  kSequence,  ///< q_j between two position-based ones: tracked in order, by angular progress
};

/// One key orientation, in the order they appear along the stunt. The defaults are the stunt
/// files' (stunts/README.md).
struct KeyOrientation {
  KeyOrientationKind kind = KeyOrientationKind::kPosition;
  int waypoint = -1;               ///< kPosition: index into StuntSpec::waypoints (0-based)
  Quat q = Quat::Identity();       ///< target base orientation in the trigger frame
  double threshold = 30.0 * kDegToRad;  ///< kPosition: terminate when theta > threshold [rad]
  double advance = 20.0 * kDegToRad;    ///< kSequence: target met when theta < advance [rad]
  double tolerance = 6.0 * kDegToRad;   ///< kSequence: terminate when theta exceeds its running
                                   ///< minimum by more than this (noise allowance) [rad]
  Vec3 rpy_deg = Vec3::Zero();     ///< (roll, pitch, yaw) as written in the stunt file [deg],
                                   ///< for display only (q is what counts); from q when the
                                   ///< file gave a quaternion
};

/// Everything a stunt file defines.
struct StuntSpec {
  std::string name;         ///< e.g. "MiniHop"; DDS and the CLI match it case-insensitively
  std::string description;
  std::string source;       ///< the file it came from
  std::vector<Waypoint> waypoints;  ///< p_1..p_n in the trigger frame, d strictly increasing
  double margin = 0.30;             ///< d_margin: a waypoint is reached within this [m] (the
                                    ///< paper's value for every stunt; a file's default)
  std::vector<KeyOrientation> key_orientations;
  DenseCurve dense;                 ///< the dense guideline (for plots and distance metrics)
  double length() const { return waypoints.empty() ? 0.0 : waypoints.back().d; }
};

/// Orientation from roll, pitch, yaw in degrees as users write them in stunt files:
/// roll + = right side down (about +x), pitch + = nose up (the paper's sign: a positive
/// pitch before landing means rear wheel first; about -y), yaw + = left (about +z);
/// applied yaw, then pitch, then roll (intrinsic z-y-x).
Quat QuatFromRollPitchYawDeg(double roll_deg, double pitch_deg, double yaw_deg);
/// The inverse of QuatFromRollPitchYawDeg, in degrees: (roll, pitch, yaw).
Vec3 RollPitchYawDegFromQuat(const Quat& q);
/// The paper's angular difference theta = 2 acos(|q_a . q_b|) in [0, pi] [rad].
double OrientationDistance(const Quat& a, const Quat& b);

/// Reads a stunt file (see stunts/README.md for the format). Relative paths inside it
/// (a point-list file) are relative to the stunt file's folder. Throws StuntError naming
/// the file, the field and the fix.
StuntSpec LoadStunt(const std::string& path);
/// Parses stunt YAML text; `origin` names it in errors, `base_dir` resolves relative paths.
StuntSpec ParseStunt(const std::string& yaml_text, const std::string& origin,
                     const std::string& base_dir);
/// The stunt with its guideline's heights (z) times `scale` (> 0), for a height
/// curriculum: every waypoint keeps its place along the curve (its fraction of the dense
/// curve between the same two samples), its d_i is the scaled curve's arc length there, and
/// the key orientations stay on their waypoints.
StuntSpec ScaleStuntHeight(const StuntSpec& stunt, double scale);
/// Two passes of the guideline that the actor may not tell apart (ours; `umv guideline check`
/// warns of them): waypoints `first` < `second`, more than two margins apart along the line,
/// lie within half the margin of each other and the line enters both in about the same direction,
/// but goes on from them differently. The actor observes its position in the trigger frame
/// (with task.observations.heading, its heading too) and not its progress along the line, so
/// at such a place one observation asks for two motions.
struct LineAlias {
  int first = -1;            ///< 0-based waypoint index
  int second = -1;           ///< 0-based waypoint index, > first
  double distance = 0.0;     ///< |p_first - p_second| [m]
  double entry_deg = 0.0;    ///< angle between the directions the line enters them [deg]
  double split_deg = 0.0;    ///< largest angle between the next segments' directions [deg]
};
/// Segments after the two waypoints that FindLineAliases compares by default.
inline constexpr int kLineAliasLookahead = 3;
/// Every such pair: entry within `entry_max_deg`, split of at least `split_min_deg` within
/// the next `lookahead` segments (the line enters waypoint 1 from the trigger point).
std::vector<LineAlias> FindLineAliases(const StuntSpec& stunt, double entry_max_deg = 15.0,
                                       double split_min_deg = 45.0,
                                       int lookahead = kLineAliasLookahead);
/// Human-readable listing: waypoints with arc lengths, margin, key orientations in degrees.
std::string DescribeStunt(const StuntSpec& stunt);

}  // namespace rl
