// Recorded episodes (umv eval --record, umv serve --record): every body's pose, the joint
// angles, the mode and the active waypoint at the policy rate, and the stunt events, as
// JSON lines. umv replay turns them into a 3D page and SVG views (rl/replay.h).
//
// Format "linerides-recording", version 1: UTF-8, one JSON object per line, each with a
// "type". In file order:
//   header       {"type":"header","format":"linerides-recording","version":1,"source":S,
//                 "policy_dt":0.02,"bodies":[{"name":"frame","shape":"box"|"wheel",
//                 "size":[a,b,c]},...],"joints":["upper_body",...]}
//                 box size: full extents along the body's x, y, z [m]; wheel size: outer
//                 radius, width, tyre tube radius [m], axle along the body's y.
//   per episode:
//   episode      {"type":"episode","episode":k,"seed":s}
//   frame        {"type":"frame","t":t,"mode":0|1,"attempt":a,"waypoint":w,
//                 "bodies":[x,y,z,qw,qx,qy,qz, ... for each body in header order],
//                 "joints":[...]}   (world frame, z up [m]; joints [rad]; mode 1 = stunt;
//                 attempt: 0-based stunt of the episode, -1 before the first; waypoint:
//                 how many of the attempt's waypoints are reached)
//   event        {"type":"event","event":"triggered"|"waypoint"|"key"|"succeeded"|"failed",
//                 "t":t,"attempt":a, ...}: "triggered" adds "stunt":{"name","margin",
//                 "trigger":[x,y,z,yaw],"waypoints":[[x,y,z],...],"guideline":[[x,y,z],...],
//                 "keys":[{"waypoint":i,"q":[w,x,y,z]}]} (the stunt as triggered, in its
//                 trigger frame: origin at the base, x along the heading); "waypoint" adds
//                 "reached" (count); "key" adds "met" (how many of "keys" are met; they are
//                 met in order); "failed" adds
//                 "reason" and "waypoint" (0-based, the one it was heading for).
//                 An event line comes just before the frame of the same time.
//   episode_end  {"type":"episode_end","episode":k,"frames":n,"reason":R}
//   end          {"type":"end","episodes":E}
// Positions are written to 1e-5 m, quaternions to 1e-6, times to 1e-4 s.
#pragma once

#include <cstdint>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include "common/fields.h"
#include "rl/guideline.h"
#include "rl/robot.h"

namespace rl {

class LineRideEnv;
struct StuntEvent;

inline constexpr const char* kRecordingFormat = "linerides-recording";
inline constexpr int kRecordingVersion = 1;

/// A recording that cannot be read (or replayed): the message names the file, the line and
/// the problem. Bad input, like the other ConfigErrors (umv exits with 2).
using RecordingError = common::ConfigError;

struct RecordedFrame {
  double t = 0.0;     ///< episode time [s]
  int mode = 0;       ///< 0 driving, 1 stunt
  int attempt = -1;   ///< stunt of the episode (0-based), -1 before the first trigger
  int waypoint = 0;   ///< waypoints of the attempt reached so far
  std::vector<BodyPose> bodies;
  std::vector<double> joints;
};

/// One triggered stunt with its geometry and what happened to it.
struct RecordedStunt {
  int attempt = 0;
  std::string name;
  double margin = 0.0;
  double t_trigger = 0.0;
  Vec3 trigger_position = Vec3::Zero();  ///< world [m]
  double trigger_yaw = 0.0;              ///< [rad]
  std::vector<Vec3> waypoints, guideline;  ///< trigger frame
  struct Key {
    int waypoint = -1;
    Quat q = Quat::Identity();  ///< trigger frame
  };
  std::vector<Key> keys;           ///< position key orientations, in waypoint order
  std::vector<double> reached_t;   ///< when each reached waypoint was reached [s]
  std::vector<double> keys_met_t;  ///< when each met key orientation was met [s]
  std::string result;              ///< "", "succeeded" or "failed"
  double t_end = -1.0;             ///< when it ended [s], -1 if it did not
  std::string failure;             ///< reason when failed
  int failed_waypoint = -1;        ///< 0-based, when failed
  /// Trigger frame to world frame, and back, for points and orientations.
  Vec3 ToWorld(const Vec3& p) const;
  Quat ToWorld(const Quat& q) const;
  Vec3 ToTrigger(const Vec3& p) const;
  Quat ToTrigger(const Quat& q) const;
};

struct RecordedEpisode {
  int index = 0;
  std::uint64_t seed = 0;
  std::vector<RecordedFrame> frames;
  std::vector<RecordedStunt> stunts;
  std::string end_reason;  ///< e.g. "done", "fell", "service stopped"
};

struct Recording {
  std::string path;      ///< the file it was read from
  std::string source;    ///< the policy (or service) that produced it
  double policy_dt = 0.02;
  std::vector<BodyShape> bodies;
  std::vector<std::string> joints;
  std::vector<RecordedEpisode> episodes;
};

/// Builds one episode from a LineRideEnv: Begin after the reset, Step after each step with
/// the events of that step (those added since the previous call, in order).
class EpisodeRecorder {
 public:
  void Begin(const LineRideEnv& env, int index, std::uint64_t seed);
  void Step(const LineRideEnv& env, std::span<const StuntEvent> events);
  RecordedEpisode Finish(const std::string& reason);
  bool active() const { return active_; }

 private:
  void AddFrame(const LineRideEnv& env);
  RecordedEpisode episode_;
  bool active_ = false;
  std::size_t num_bodies_ = 0;         // the robot's, read once in Begin
  std::vector<double> velocities_;     // ReadJoints' other output, not recorded
};

/// Writes a recording as it grows: the header at once, an episode at a time, and the end
/// line on Close(), which renames "<path>.part" to `path` (an interrupted run leaves only the
/// .part file; nothing already at `path` is touched before then).
class RecordingWriter {
 public:
  /// Throws common::ConfigError when the file cannot be created.
  RecordingWriter(const std::string& path, const std::string& source, double policy_dt,
                  const std::vector<BodyShape>& bodies, const std::vector<std::string>& joints);
  ~RecordingWriter();  ///< without Close(): the .part file is left behind
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;
  void Append(const RecordedEpisode& episode);
  void Close();
  int episodes() const { return episodes_; }

 private:
  std::string path_, part_;
  std::ofstream out_;
  std::size_t bodies_ = 0;
  int episodes_ = 0;
  bool closed_ = false;
};

/// Writes a whole recording with RecordingWriter (source, bodies, joints, episodes).
void WriteRecording(const std::string& path, const Recording& recording);

/// Reads a recording; throws RecordingError naming the file, the line and the problem
/// (not JSON, truncated, another format or version, a field missing or of the wrong size).
Recording ReadRecording(const std::string& path);

}  // namespace rl
