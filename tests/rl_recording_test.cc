// rl/recording and rl/replay: a recorded evaluation reads back to the simulated base
// positions, the body shapes and reset pose match the UMV's parameters, same seed gives the
// same bytes, and truncated, wrong-version or malformed files are refused with the line.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rl/evaluation.h"
#include "rl/replay.h"
#include "rl/runner.h"

namespace rl {
namespace {

namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("umv_rec_" + std::to_string(::getpid()) + "_" + name)).string();
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// one evaluation episode of the shipped MiniHop policy, recorded, with the simulated base
// paths of its attempts (EvalResult::trajectories, straight from the env)
struct Recorded {
  EvalResult result;
  std::string path;
};

Recorded RecordMiniHop(const std::string& name, int threads = 1) {
  const Policy policy = LoadPolicy("policies/minihop/policy.bin");
  const StuntSpec stunt = LoadStunt("stunts/minihop.yaml");
  EvalConfig c;
  c.episodes = 2;
  c.threads = threads;
  c.seed = 4242;
  c.trajectories = 6;
  c.record = true;
  Recorded r{Evaluate(policy, stunt, PolicyTask(policy, "policies/minihop/policy.bin"), umv::UmvParams{}, c),
             TempPath(name)};
  r.result.recording.source = "test";
  WriteRecording(r.path, r.result.recording);
  return r;
}

TEST(RecordingTest, ReplayedBasePositionsEqualTheSimulatedOnes) {
  const Recorded r = RecordMiniHop("roundtrip.jsonl");
  const Recording read = ReadRecording(r.path);
  ASSERT_EQ(read.episodes.size(), 2u);
  EXPECT_EQ(read.source, "test");
  EXPECT_DOUBLE_EQ(read.policy_dt, 0.02);
  ASSERT_EQ(r.result.trajectories.size(), static_cast<std::size_t>(r.result.attempts));
  // the replay's aligned trials are the attempts in their trigger frames: the same points
  // as the env's own x_stunt, to the file's 1e-5 m (plus the trigger frame's rounding)
  ReplayOptions o;
  o.align = true;
  o.margin_s = 0.0;
  const std::vector<ReplayTrial> trials = ReplayTrials({read}, o);
  ASSERT_EQ(trials.size(), r.result.trajectories.size());
  std::size_t compared = 0;
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const std::vector<Vec3>& sim = r.result.trajectories[i].points;  // trigger, then each step
    const ReplayTrial& t = trials[i];
    ASSERT_EQ(t.frames.size(), sim.size()) << "attempt " << i;
    EXPECT_NEAR(t.frames.front().t, 0.0, 1e-9);
    for (std::size_t k = 0; k < sim.size(); ++k) {
      EXPECT_LT((t.frames[k].bodies.front().position - sim[k]).norm(), 5e-5) << i << " " << k;
      ++compared;
    }
    EXPECT_EQ(t.result == "succeeded", r.result.trajectories[i].success);
  }
  EXPECT_GT(compared, 100u);
  // the world-frame frames: every body's orientation is a unit quaternion, time at 50 Hz
  for (const RecordedEpisode& e : read.episodes) {
    for (std::size_t k = 1; k < e.frames.size(); ++k)
      ASSERT_NEAR(e.frames[k].t - e.frames[k - 1].t, 0.02, 2e-4);
    for (const RecordedFrame& f : e.frames)
      for (const BodyPose& b : f.bodies) ASSERT_NEAR(b.orientation.norm(), 1.0, 1e-5);
  }
  fs::remove(r.path);
}

TEST(RecordingTest, ShapesAndResetPoseMatchTheParameters) {
  const Recorded r = RecordMiniHop("shapes.jsonl");
  const Recording read = ReadRecording(r.path);
  ASSERT_EQ(read.bodies.size(), 6u);
  EXPECT_EQ(read.bodies[0].name, "frame");
  EXPECT_EQ(read.joints, (std::vector<std::string>{"upper_body", "lower_body", "fork"}));
  const umv::UmvParams p;
  for (int w : {2, 3}) {  // the wheels: outer radius, width, tube radius from umv.yaml
    EXPECT_TRUE(read.bodies[static_cast<std::size_t>(w)].wheel);
    EXPECT_NEAR(read.bodies[static_cast<std::size_t>(w)].size.x(), p.geometry.wheel_radius, 1e-12);
    EXPECT_NEAR(read.bodies[static_cast<std::size_t>(w)].size.y(), p.geometry.wheel_width, 1e-12);
    EXPECT_NEAR(read.bodies[static_cast<std::size_t>(w)].size.z(), p.geometry.tyre_tube_radius, 1e-12);
  }
  const BodyShape& battery = read.bodies[5];
  EXPECT_FALSE(battery.wheel);
  EXPECT_NEAR(battery.size.x(), p.geometry.upper_box_length, 1e-12);
  EXPECT_NEAR(battery.size.y(), p.geometry.upper_box_width, 1e-12);
  EXPECT_NEAR(battery.size.z(), p.geometry.upper_box_height, 1e-12);
  // at reset both wheels stand on the ground, a wheelbase apart; joints at their nominal pose
  const RecordedFrame& f = read.episodes[0].frames.front();
  EXPECT_NEAR(f.t, 0.0, 1e-12);
  EXPECT_EQ(f.mode, 0);
  EXPECT_EQ(f.attempt, -1);
  EXPECT_NEAR(f.bodies[2].position.z(), p.geometry.wheel_radius, 0.01);
  EXPECT_NEAR(f.bodies[3].position.z(), p.geometry.wheel_radius, 0.01);
  EXPECT_NEAR((f.bodies[2].position - f.bodies[3].position).norm(), p.geometry.wheelbase, 0.01);
  EXPECT_NEAR(f.joints[0], p.actuators.upper_body.nominal, 0.02);
  EXPECT_NEAR(f.joints[1], p.actuators.lower_body.nominal, 0.02);
  // the stunt events: every trigger of the evaluation, each with the MiniHop's geometry
  const StuntSpec stunt = LoadStunt("stunts/minihop.yaml");
  std::size_t triggered = 0, succeeded = 0;
  for (const RecordedEpisode& e : read.episodes) {
    triggered += e.stunts.size();
    for (const RecordedStunt& s : e.stunts) succeeded += s.result == "succeeded" ? 1 : 0;
    ASSERT_LE(e.stunts.size(), 3u);
    for (const RecordedStunt& s : e.stunts) {
      EXPECT_EQ(s.name, "MiniHop");
      EXPECT_EQ(s.waypoints.size(), stunt.waypoints.size());
      EXPECT_LE(s.reached_t.size(), s.waypoints.size());
      if (s.result == "succeeded") {
        EXPECT_EQ(s.reached_t.size(), s.waypoints.size());
      }
      // the trigger pose is the base pose of the frame at the trigger time
      const auto at = std::find_if(e.frames.begin(), e.frames.end(),
                                   [&](const RecordedFrame& fr) { return std::abs(fr.t - s.t_trigger) < 1e-6; });
      ASSERT_NE(at, e.frames.end());
      EXPECT_LT((at->bodies.front().position - s.trigger_position).norm(), 5e-5);
    }
  }
  EXPECT_EQ(triggered, static_cast<std::size_t>(r.result.attempts));
  EXPECT_EQ(succeeded, static_cast<std::size_t>(r.result.successes));
  fs::remove(r.path);
}

TEST(RecordingTest, SameSeedSameBytesOnAnyThreadCount) {
  const Recorded a = RecordMiniHop("seed_a.jsonl", 1);
  const Recorded b = RecordMiniHop("seed_b.jsonl", 2);
  EXPECT_EQ(Slurp(a.path), Slurp(b.path));
  fs::remove(a.path);
  fs::remove(b.path);
}

// ReadRecording's message for a file holding `text`
std::string ReadError(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  std::ofstream(path, std::ios::binary) << text;
  std::string message;
  try {
    ReadRecording(path);
  } catch (const RecordingError& e) {
    message = e.what();
  }
  fs::remove(path);
  EXPECT_NE(message.find(path), std::string::npos) << message;  // names the file
  return message;
}

TEST(RecordingTest, BrokenFilesAreRefusedWithTheLineAndTheProblem) {
  const Recorded r = RecordMiniHop("broken.jsonl");
  const std::string whole = Slurp(r.path);
  fs::remove(r.path);
  // cut at a line end: no end line
  const std::size_t mid = whole.find('\n', whole.size() / 2);
  EXPECT_NE(ReadError("a", whole.substr(0, mid + 1)).find("truncated"), std::string::npos);
  // cut inside a line
  EXPECT_NE(ReadError("b", whole.substr(0, mid - 10)).find("truncated"), std::string::npos);
  // another version
  std::string v2 = whole;
  v2.replace(v2.find("\"version\":1"), 11, "\"version\":2");
  EXPECT_NE(ReadError("c", v2).find("recording version 2"), std::string::npos);
  // not a recording at all
  EXPECT_NE(ReadError("d", "{\"type\":\"header\",\"format\":\"other\"}\n").find("not a LineRides recording"),
            std::string::npos);
  EXPECT_NE(ReadError("e", "").find("empty"), std::string::npos);
  // a frame with a body missing: the line number and the field
  const std::size_t frame = whole.find("{\"type\":\"frame\"");
  const int line = static_cast<int>(std::count(whole.begin(), whole.begin() + static_cast<long>(frame), '\n')) + 1;
  std::string short_frame = whole;
  const std::size_t bodies = short_frame.find("\"bodies\":[", frame) + 10;
  short_frame.erase(bodies, short_frame.find(',', bodies) + 1 - bodies);  // drop one number
  const std::string m = ReadError("f", short_frame);
  EXPECT_NE(m.find(":" + std::to_string(line) + ": 'bodies' must be a list of 42 numbers"), std::string::npos) << m;
}

TEST(RecordingTest, WriterLeavesOnlyAPartFileUntilClosed) {
  const std::string path = TempPath("part.jsonl");
  std::ofstream(path) << "old";
  {
    RecordingWriter w(path, "test", 0.02, {}, {});
    w.Append(RecordedEpisode{});
    EXPECT_TRUE(fs::exists(path + ".part"));
    EXPECT_EQ(Slurp(path), "old");  // untouched until Close
  }
  EXPECT_EQ(Slurp(path), "old");    // destroyed without Close: still untouched
  RecordingWriter w(path, "test", 0.02, {}, {});
  w.Close();
  EXPECT_FALSE(fs::exists(path + ".part"));
  EXPECT_EQ(ReadRecording(path).episodes.size(), 0u);
  fs::remove(path);
  fs::remove(path + ".part");
}

}  // namespace
}  // namespace rl
