#include "rl/recording.h"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <filesystem>

#include "common/fields.h"
#include "rl/tasks/lineride.h"

namespace rl {
namespace {

using nlohmann::json;

void AppendNumber(std::string& out, double v, int digits) {
  // -0.00000 reads back as 0, but keeps the file stable and short as 0
  std::string s = fmt::format("{:.{}f}", v, digits);
  if (s.find_first_not_of("-0.") == std::string::npos) s = "0";
  out += s;
}

std::string VecList(const std::vector<Vec3>& points) {
  std::string o = "[";
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i) o += ',';
    o += '[';
    for (int k = 0; k < 3; ++k) {
      if (k) o += ',';
      AppendNumber(o, points[i][k], 5);
    }
    o += ']';
  }
  return o + "]";
}

std::string QuatList(const Quat& q) {
  std::string o = "[";
  const double c[4] = {q.w(), q.x(), q.y(), q.z()};
  for (int k = 0; k < 4; ++k) {
    if (k) o += ',';
    AppendNumber(o, c[k], 6);
  }
  return o + "]";
}

std::string FrameLine(const RecordedFrame& f) {
  std::string o = "{\"type\":\"frame\",\"t\":";
  AppendNumber(o, f.t, 4);
  o += fmt::format(",\"mode\":{},\"attempt\":{},\"waypoint\":{},\"bodies\":[", f.mode, f.attempt,
                   f.waypoint);
  for (std::size_t b = 0; b < f.bodies.size(); ++b) {
    const BodyPose& p = f.bodies[b];
    if (b) o += ',';
    for (int k = 0; k < 3; ++k) {
      if (k) o += ',';
      AppendNumber(o, p.position[k], 5);
    }
    const double q[4] = {p.orientation.w(), p.orientation.x(), p.orientation.y(), p.orientation.z()};
    for (double c : q) {
      o += ',';
      AppendNumber(o, c, 6);
    }
  }
  o += "],\"joints\":[";
  for (std::size_t j = 0; j < f.joints.size(); ++j) {
    if (j) o += ',';
    AppendNumber(o, f.joints[j], 5);
  }
  return o + "]}\n";
}

std::string EventHead(const char* event, double t, int attempt) {
  std::string o = fmt::format("{{\"type\":\"event\",\"event\":\"{}\",\"t\":", event);
  AppendNumber(o, t, 4);
  return o + fmt::format(",\"attempt\":{}", attempt);
}

std::string TriggerLine(const RecordedStunt& s) {
  std::string o = EventHead("triggered", s.t_trigger, s.attempt);
  o += ",\"stunt\":{\"name\":" + json(s.name).dump() + ",\"margin\":";
  AppendNumber(o, s.margin, 5);
  o += ",\"trigger\":[";
  for (int k = 0; k < 3; ++k) {
    AppendNumber(o, s.trigger_position[k], 5);
    o += ',';
  }
  AppendNumber(o, s.trigger_yaw, 6);
  o += "],\"waypoints\":" + VecList(s.waypoints) + ",\"guideline\":" + VecList(s.guideline) +
       ",\"keys\":[";
  for (std::size_t i = 0; i < s.keys.size(); ++i)
    o += fmt::format("{}{{\"waypoint\":{},\"q\":{}}}", i ? "," : "", s.keys[i].waypoint,
                     QuatList(s.keys[i].q));
  return o + "]}}\n";
}

// the lines of one episode in time order: each event before the frame of its step
std::string EpisodeText(const RecordedEpisode& e) {
  struct Timed {
    double t;
    int order;  // events before the frame of the same time
    std::string line;
  };
  std::vector<Timed> lines;
  for (const RecordedStunt& s : e.stunts) {
    lines.push_back({s.t_trigger, 0, TriggerLine(s)});
    for (std::size_t w = 0; w < s.reached_t.size(); ++w)
      lines.push_back({s.reached_t[w], 0,
                       EventHead("waypoint", s.reached_t[w], s.attempt) +
                           fmt::format(",\"reached\":{}}}\n", w + 1)});
    for (std::size_t k = 0; k < s.keys_met_t.size(); ++k)
      lines.push_back({s.keys_met_t[k], 0,
                       EventHead("key", s.keys_met_t[k], s.attempt) +
                           fmt::format(",\"met\":{}}}\n", k + 1)});
    if (s.result == "succeeded")
      lines.push_back({s.t_end, 0, EventHead("succeeded", s.t_end, s.attempt) + "}\n"});
    else if (s.result == "failed")
      lines.push_back({s.t_end, 0,
                       EventHead("failed", s.t_end, s.attempt) +
                           fmt::format(",\"reason\":{},\"waypoint\":{}}}\n", json(s.failure).dump(),
                                       s.failed_waypoint)});
  }
  for (const RecordedFrame& f : e.frames) lines.push_back({f.t, 1, FrameLine(f)});
  std::stable_sort(lines.begin(), lines.end(), [](const Timed& a, const Timed& b) {
    // times are multiples of the policy step: compare them rounded as written
    const long long ta = std::llround(a.t * 1e4), tb = std::llround(b.t * 1e4);
    return ta != tb ? ta < tb : a.order < b.order;
  });
  std::string o = fmt::format("{{\"type\":\"episode\",\"episode\":{},\"seed\":{}}}\n", e.index, e.seed);
  for (const Timed& l : lines) o += l.line;
  o += fmt::format("{{\"type\":\"episode_end\",\"episode\":{},\"frames\":{},\"reason\":{}}}\n",
                   e.index, e.frames.size(), json(e.end_reason).dump());
  return o;
}

// reading: errors name the file and the line
struct LineReader {
  const std::string& path;
  int line = 0;
  [[noreturn]] void Fail(const std::string& what) const {
    throw RecordingError(fmt::format("{}:{}: {}", path, line, what));
  }
  const json& Get(const json& j, const char* key) const {
    const auto it = j.find(key);
    if (it == j.end()) Fail(fmt::format("'{}' is missing", key));
    return *it;
  }
  double Number(const json& j, const char* key) const {
    const json& v = Get(j, key);
    if (!v.is_number()) Fail(fmt::format("'{}' must be a number", key));
    return v.get<double>();
  }
  int Int(const json& j, const char* key) const {
    const json& v = Get(j, key);
    if (!v.is_number_integer()) Fail(fmt::format("'{}' must be an integer", key));
    return v.get<int>();
  }
  std::string String(const json& j, const char* key) const {
    const json& v = Get(j, key);
    if (!v.is_string()) Fail(fmt::format("'{}' must be a string", key));
    return v.get<std::string>();
  }
  std::vector<double> Numbers(const json& j, const char* key, std::size_t size) const {
    const json& v = Get(j, key);
    if (!v.is_array() || (size != 0 && v.size() != size))
      Fail(size ? fmt::format("'{}' must be a list of {} numbers", key, size)
                : fmt::format("'{}' must be a list of numbers", key));
    std::vector<double> out;
    for (const json& x : v) {
      if (!x.is_number()) Fail(fmt::format("'{}' must hold numbers only", key));
      out.push_back(x.get<double>());
    }
    return out;
  }
  std::vector<Vec3> Points(const json& j, const char* key) const {
    const json& v = Get(j, key);
    if (!v.is_array()) Fail(fmt::format("'{}' must be a list of [x, y, z]", key));
    std::vector<Vec3> out;
    for (const json& p : v) {
      if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
        Fail(fmt::format("'{}' must be a list of [x, y, z]", key));
      out.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    }
    return out;
  }
};

}  // namespace

Vec3 RecordedStunt::ToWorld(const Vec3& p) const {
  return trigger_position + Eigen::AngleAxisd(trigger_yaw, Vec3::UnitZ()) * p;
}
Quat RecordedStunt::ToWorld(const Quat& q) const { return Quat(Eigen::AngleAxisd(trigger_yaw, Vec3::UnitZ())) * q; }
Vec3 RecordedStunt::ToTrigger(const Vec3& p) const {
  return Eigen::AngleAxisd(-trigger_yaw, Vec3::UnitZ()) * (p - trigger_position);
}
Quat RecordedStunt::ToTrigger(const Quat& q) const {
  return Quat(Eigen::AngleAxisd(-trigger_yaw, Vec3::UnitZ())) * q;
}

// ---- recorder ------------------------------------------------------------------------------

void EpisodeRecorder::Begin(const LineRideEnv& env, int index, std::uint64_t seed) {
  episode_ = RecordedEpisode{};
  episode_.index = index;
  episode_.seed = seed;
  active_ = true;
  num_bodies_ = env.robot().BodyShapes().size();
  velocities_.resize(static_cast<std::size_t>(env.robot().num_joint_velocities()));
  AddFrame(env);
}

void EpisodeRecorder::Step(const LineRideEnv& env, std::span<const StuntEvent> events) {
  for (const StuntEvent& e : events) {
    if (e.type == StuntEvent::Type::kTriggered) {
      const StuntSpec& spec = env.active_stunt();
      RecordedStunt s;
      s.attempt = e.attempt;
      s.name = spec.name;
      s.margin = spec.margin;
      s.t_trigger = e.time;
      s.trigger_position = env.trigger_position();
      s.trigger_yaw = env.trigger_yaw();
      for (const Waypoint& w : spec.waypoints) s.waypoints.push_back(w.p);
      s.guideline = spec.dense.points;
      for (const KeyOrientation& k : spec.key_orientations)
        if (k.kind == KeyOrientationKind::kPosition) s.keys.push_back({k.waypoint, k.q});
      episode_.stunts.push_back(std::move(s));
      continue;
    }
    if (episode_.stunts.empty() || episode_.stunts.back().attempt != e.attempt) continue;
    RecordedStunt& s = episode_.stunts.back();
    switch (e.type) {
      case StuntEvent::Type::kWaypointReached:
        while (static_cast<int>(s.reached_t.size()) < e.waypoint) s.reached_t.push_back(e.time);
        break;
      case StuntEvent::Type::kKeyOrientationMet:
        s.keys_met_t.push_back(e.time);
        break;
      case StuntEvent::Type::kSucceeded:
        s.result = "succeeded";
        s.t_end = e.time;
        break;
      case StuntEvent::Type::kFailed:
        s.result = "failed";
        s.t_end = e.time;
        s.failure = std::string(StuntFailureName(e.failure));
        s.failed_waypoint = e.waypoint;
        break;
      default:
        break;
    }
  }
  AddFrame(env);
}

void EpisodeRecorder::AddFrame(const LineRideEnv& env) {
  RecordedFrame f;
  f.t = env.time();
  f.mode = env.mode() == Mode::kStunt ? 1 : 0;
  f.attempt = episode_.stunts.empty() ? -1 : episode_.stunts.back().attempt;
  f.waypoint = episode_.stunts.empty() ? 0 : static_cast<int>(episode_.stunts.back().reached_t.size());
  const Robot& robot = env.robot();
  f.bodies.resize(num_bodies_);
  robot.ReadBodyPoses(f.bodies);
  f.joints.resize(static_cast<std::size_t>(robot.num_joint_positions()));
  robot.ReadJoints(f.joints, velocities_);
  episode_.frames.push_back(std::move(f));
}

RecordedEpisode EpisodeRecorder::Finish(const std::string& reason) {
  active_ = false;
  episode_.end_reason = reason;
  return std::move(episode_);
}

// ---- writer --------------------------------------------------------------------------------

RecordingWriter::RecordingWriter(const std::string& path, const std::string& source,
                                 double policy_dt, const std::vector<BodyShape>& bodies,
                                 const std::vector<std::string>& joints)
    : path_(path), part_(path + ".part"), bodies_(bodies.size()) {
  out_.open(part_, std::ios::trunc | std::ios::binary);
  if (!out_)
    throw common::ConfigError(part_ + ": cannot write the recording (does the folder exist and is it writable?)");
  json h;
  h["type"] = "header";
  h["format"] = kRecordingFormat;
  h["version"] = kRecordingVersion;
  h["source"] = source;
  h["policy_dt"] = policy_dt;
  h["bodies"] = json::array();
  for (const BodyShape& b : bodies)
    h["bodies"].push_back({{"name", b.name},
                           {"shape", b.wheel ? "wheel" : "box"},
                           {"size", {b.size.x(), b.size.y(), b.size.z()}}});
  h["joints"] = joints;
  out_ << h.dump() << "\n";
}

RecordingWriter::~RecordingWriter() = default;

void RecordingWriter::Append(const RecordedEpisode& episode) {
  out_ << EpisodeText(episode);
  out_.flush();
  if (!out_) throw std::runtime_error(part_ + ": write failed (disk full?)");
  ++episodes_;
}

void RecordingWriter::Close() {
  if (closed_) return;
  closed_ = true;
  out_ << fmt::format("{{\"type\":\"end\",\"episodes\":{}}}\n", episodes_);
  out_.close();
  if (!out_) throw std::runtime_error(part_ + ": write failed (disk full?)");
  std::error_code ec;
  std::filesystem::rename(part_, path_, ec);
  if (ec) throw std::runtime_error(path_ + ": cannot replace the file: " + ec.message());
}

void WriteRecording(const std::string& path, const Recording& recording) {
  RecordingWriter w(path, recording.source, recording.policy_dt, recording.bodies, recording.joints);
  for (const RecordedEpisode& e : recording.episodes) w.Append(e);
  w.Close();
}

// ---- reader --------------------------------------------------------------------------------

Recording ReadRecording(const std::string& path) {
  try {
    common::CheckRegularFile(path, "the recording", "umv eval --record FILE writes one",
                             common::kStateFileLimit);
  } catch (const common::ConfigError& e) {
    throw RecordingError(e.what());
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RecordingError(path + ": cannot open the recording (check the path; umv eval --record FILE writes one)");
  Recording r;
  r.path = path;
  LineReader rd{path};
  std::string text;
  bool ended = false, in_episode = false;
  std::size_t nb = 0, nj = 0;
  RecordedEpisode* ep = nullptr;
  while (std::getline(in, text)) {
    ++rd.line;
    if (ended) rd.Fail("text after the end line");
    json j;
    try {
      j = json::parse(text);
    } catch (const json::parse_error&) {
      rd.Fail(in.eof() ? "the line is cut short: the recording is truncated (was it interrupted?)"
                       : "not a JSON object");
    }
    if (!j.is_object()) rd.Fail("not a JSON object");
    const std::string type = rd.String(j, "type");
    if (rd.line == 1) {
      if (type != "header" || !j.contains("format") || j["format"] != kRecordingFormat)
        rd.Fail(fmt::format("not a LineRides recording (the first line must be the header "
                            "with \"format\":\"{}\")", kRecordingFormat));
      const int version = rd.Int(j, "version");
      if (version != kRecordingVersion)
        rd.Fail(fmt::format("recording version {}: this umv reads version {} (record it again "
                            "with this umv)", version, kRecordingVersion));
      r.source = rd.String(j, "source");
      r.policy_dt = rd.Number(j, "policy_dt");
      for (const json& b : rd.Get(j, "bodies")) {
        BodyShape s;
        s.name = rd.String(b, "name");
        const std::string shape = rd.String(b, "shape");
        if (shape != "box" && shape != "wheel") rd.Fail("a body's shape must be box or wheel");
        s.wheel = shape == "wheel";
        const auto size = rd.Numbers(b, "size", 3);
        s.size = Vec3(size[0], size[1], size[2]);
        r.bodies.push_back(s);
      }
      for (const json& n : rd.Get(j, "joints")) r.joints.push_back(n.get<std::string>());
      nb = r.bodies.size();
      nj = r.joints.size();
      continue;
    }
    if (type == "episode") {
      if (in_episode) rd.Fail("an episode starts before the last one ended");
      r.episodes.emplace_back();
      ep = &r.episodes.back();
      ep->index = rd.Int(j, "episode");
      ep->seed = rd.Get(j, "seed").get<std::uint64_t>();
      in_episode = true;
    } else if (type == "end") {
      if (in_episode) rd.Fail("the end line comes inside an episode");
      if (rd.Int(j, "episodes") != static_cast<int>(r.episodes.size()))
        rd.Fail(fmt::format("the end line counts {} episodes, the file has {}", rd.Int(j, "episodes"),
                            r.episodes.size()));
      ended = true;
    } else {
      if (!in_episode) rd.Fail(fmt::format("a '{}' line outside an episode", type));
      if (type == "frame") {
        RecordedFrame f;
        f.t = rd.Number(j, "t");
        f.mode = rd.Int(j, "mode");
        f.attempt = rd.Int(j, "attempt");
        f.waypoint = rd.Int(j, "waypoint");
        const auto b = rd.Numbers(j, "bodies", 7 * nb);
        for (std::size_t i = 0; i < nb; ++i) {
          const double* v = &b[7 * i];
          f.bodies.push_back({Vec3(v[0], v[1], v[2]), Quat(v[3], v[4], v[5], v[6])});
        }
        f.joints = rd.Numbers(j, "joints", nj);
        ep->frames.push_back(std::move(f));
      } else if (type == "event") {
        const std::string event = rd.String(j, "event");
        const double t = rd.Number(j, "t");
        const int attempt = rd.Int(j, "attempt");
        if (event == "triggered") {
          const json& s = rd.Get(j, "stunt");
          RecordedStunt st;
          st.attempt = attempt;
          st.t_trigger = t;
          st.name = rd.String(s, "name");
          st.margin = rd.Number(s, "margin");
          const auto tr = rd.Numbers(s, "trigger", 4);
          st.trigger_position = Vec3(tr[0], tr[1], tr[2]);
          st.trigger_yaw = tr[3];
          st.waypoints = rd.Points(s, "waypoints");
          st.guideline = rd.Points(s, "guideline");
          for (const json& k : rd.Get(s, "keys")) {
            const auto q = rd.Numbers(k, "q", 4);
            st.keys.push_back({rd.Int(k, "waypoint"), Quat(q[0], q[1], q[2], q[3])});
          }
          ep->stunts.push_back(std::move(st));
          continue;
        }
        if (ep->stunts.empty() || ep->stunts.back().attempt != attempt)
          rd.Fail(fmt::format("a '{}' event of attempt {}, which was not triggered", event, attempt));
        RecordedStunt& st = ep->stunts.back();
        if (event == "waypoint") {
          const int reached = rd.Int(j, "reached");
          while (static_cast<int>(st.reached_t.size()) < reached) st.reached_t.push_back(t);
        } else if (event == "succeeded" || event == "failed") {
          st.result = event;
          st.t_end = t;
          if (event == "failed") {
            st.failure = rd.String(j, "reason");
            st.failed_waypoint = rd.Int(j, "waypoint");
          }
        } else if (event == "key") {
          const int met = rd.Int(j, "met");
          while (static_cast<int>(st.keys_met_t.size()) < met) st.keys_met_t.push_back(t);
        } else {
          rd.Fail(fmt::format("unknown event '{}'", event));
        }
      } else if (type == "episode_end") {
        const int frames = rd.Int(j, "frames");
        if (ep->frames.empty()) rd.Fail("an episode without frames");
        if (frames != static_cast<int>(ep->frames.size()))
          rd.Fail(fmt::format("the episode counts {} frames, the file has {}", frames, ep->frames.size()));
        ep->end_reason = rd.String(j, "reason");
        in_episode = false;
      } else {
        rd.Fail(fmt::format("unknown line type '{}'", type));
      }
    }
  }
  if (rd.line == 0) throw RecordingError(path + ": empty file, not a recording");
  if (!ended)
    throw RecordingError(fmt::format("{}: truncated: it stops after line {} without the end line "
                                     "(was the recording interrupted?)", path, rd.line));
  return r;
}

}  // namespace rl
