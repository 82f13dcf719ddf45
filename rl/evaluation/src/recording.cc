#include "rl/recording.h"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <limits>
#include <utility>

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

// reading: errors name the file and the line; the values umv never writes say how to mend it
constexpr const char* kEdited = "(was the file edited? record it again)";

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
  const json& List(const json& j, const char* key, const char* of) const {
    const json& v = Get(j, key);
    if (!v.is_array()) Fail(fmt::format("'{}' must be a list of {} {}", key, of, kEdited));
    return v;
  }
  double Number(const json& j, const char* key) const {
    const json& v = Get(j, key);
    if (!v.is_number()) Fail(fmt::format("'{}' must be a number", key));
    return v.get<double>();
  }
  int Int(const json& j, const char* key) const {
    const json& v = Get(j, key);
    if (!v.is_number_integer()) Fail(fmt::format("'{}' must be an integer", key));
    constexpr auto lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
    if (v.is_number_unsigned() ? v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi)
                               : v.get<std::int64_t>() < lo || v.get<std::int64_t>() > hi)
      Fail(fmt::format("'{}' is {}, beyond the integers from {} to {} {}", key, v.dump(), lo, hi,
                       kEdited));
    return v.get<int>();
  }
  std::uint64_t Seed(const json& j, const char* key) const {
    const json& v = Get(j, key);
    if (!v.is_number_unsigned())
      Fail(fmt::format("'{}' must be a whole number from 0 to {}, got {} {}", key,
                       std::numeric_limits<std::uint64_t>::max(), v.dump().substr(0, 40), kEdited));
    return v.get<std::uint64_t>();
  }
  std::string String(const json& j, const char* key) const {
    const json& v = Get(j, key);
    if (!v.is_string()) Fail(fmt::format("'{}' must be a string", key));
    return v.get<std::string>();
  }
  // "reached" / "met" of an attempt whose stunt has `total` waypoints or key orientations
  int Count(const json& j, const char* key, std::size_t total, const char* of, int attempt) const {
    const int n = Int(j, key);
    if (n < 1 || static_cast<std::size_t>(n) > total)
      Fail(fmt::format("'{}' is {}, but the stunt of attempt {} has {} {}{} {}", key, n, attempt,
                       total, of, total == 0 ? "" : fmt::format(": it must be from 1 to {}", total),
                       kEdited));
    return n;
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

namespace {

// Reads a recording line by line, in order: the header, then each episode's lines, then the
// end line.
class RecordingParser {
 public:
  explicit RecordingParser(const std::string& path) : rd_{path} { r_.path = path; }
  // one line of the file; `last`: it is not followed by a newline
  void Line(const std::string& text, bool last);
  Recording Finish();
  int line() const { return rd_.line; }

 private:
  json Parse(const std::string& text, bool last) const;
  void Header(const json& j, const std::string& type);
  RecordedFrame Frame(const json& j) const;
  RecordedStunt Stunt(const json& s, double t, int attempt) const;
  void Event(const json& j, RecordedEpisode& ep) const;

  LineReader rd_;
  Recording r_;
  bool ended_ = false, in_episode_ = false;
  std::size_t nb_ = 0, nj_ = 0;  // the bodies and joints of every frame
};

json RecordingParser::Parse(const std::string& text, bool last) const {
  try {
    return json::parse(text);
  } catch (const json::parse_error&) {
    rd_.Fail(last ? "the line is cut short: the recording is truncated (was it interrupted?)"
                  : "not a JSON object");
  } catch (const json::out_of_range&) {  // 1e309: nlohmann's "number overflow"
    rd_.Fail(fmt::format("a number beyond the range of a double (about 1.8e308), which umv never "
                         "writes {}", kEdited));
  }
}

void RecordingParser::Header(const json& j, const std::string& type) {
  if (type != "header" || !j.contains("format") || j["format"] != kRecordingFormat)
    rd_.Fail(fmt::format("not a LineRides recording (the first line must be the header "
                         "with \"format\":\"{}\")", kRecordingFormat));
  const int version = rd_.Int(j, "version");
  if (version != kRecordingVersion)
    rd_.Fail(fmt::format("recording version {}: this umv reads version {} (record it again "
                         "with this umv)", version, kRecordingVersion));
  r_.source = rd_.String(j, "source");
  r_.policy_dt = rd_.Number(j, "policy_dt");
  for (const json& b : rd_.List(j, "bodies", "{\"name\", \"shape\", \"size\"} objects")) {
    BodyShape s;
    s.name = rd_.String(b, "name");
    const std::string shape = rd_.String(b, "shape");
    if (shape != "box" && shape != "wheel") rd_.Fail("a body's shape must be box or wheel");
    s.wheel = shape == "wheel";
    const auto size = rd_.Numbers(b, "size", 3);
    s.size = Vec3(size[0], size[1], size[2]);
    r_.bodies.push_back(s);
  }
  for (const json& n : rd_.List(j, "joints", "joint names")) {
    if (!n.is_string())
      rd_.Fail(fmt::format("'joints' must be a list of names (strings) {}", kEdited));
    r_.joints.push_back(n.get<std::string>());
  }
  nb_ = r_.bodies.size();
  nj_ = r_.joints.size();
}

RecordedFrame RecordingParser::Frame(const json& j) const {
  RecordedFrame f;
  f.t = rd_.Number(j, "t");
  f.mode = rd_.Int(j, "mode");
  f.attempt = rd_.Int(j, "attempt");
  f.waypoint = rd_.Int(j, "waypoint");
  const auto b = rd_.Numbers(j, "bodies", 7 * nb_);
  for (std::size_t i = 0; i < nb_; ++i) {
    const double* v = &b[7 * i];
    f.bodies.push_back({Vec3(v[0], v[1], v[2]), Quat(v[3], v[4], v[5], v[6])});
  }
  f.joints = rd_.Numbers(j, "joints", nj_);
  return f;
}

RecordedStunt RecordingParser::Stunt(const json& s, double t, int attempt) const {
  RecordedStunt st;
  st.attempt = attempt;
  st.t_trigger = t;
  st.name = rd_.String(s, "name");
  st.margin = rd_.Number(s, "margin");
  const auto tr = rd_.Numbers(s, "trigger", 4);
  st.trigger_position = Vec3(tr[0], tr[1], tr[2]);
  st.trigger_yaw = tr[3];
  st.waypoints = rd_.Points(s, "waypoints");
  st.guideline = rd_.Points(s, "guideline");
  for (const json& k : rd_.List(s, "keys", "{\"waypoint\", \"q\"} objects")) {
    const auto q = rd_.Numbers(k, "q", 4);
    st.keys.push_back({rd_.Int(k, "waypoint"), Quat(q[0], q[1], q[2], q[3])});
  }
  return st;
}

void RecordingParser::Event(const json& j, RecordedEpisode& ep) const {
  const std::string event = rd_.String(j, "event");
  const double t = rd_.Number(j, "t");
  const int attempt = rd_.Int(j, "attempt");
  if (event == "triggered") {
    ep.stunts.push_back(Stunt(rd_.Get(j, "stunt"), t, attempt));
    return;
  }
  if (ep.stunts.empty() || ep.stunts.back().attempt != attempt)
    rd_.Fail(fmt::format("a '{}' event of attempt {}, which was not triggered", event, attempt));
  RecordedStunt& st = ep.stunts.back();
  if (event == "waypoint") {
    // (a count checked against the stunt: one time is kept per waypoint)
    const int reached = rd_.Count(j, "reached", st.waypoints.size(), "waypoint(s)", attempt);
    while (static_cast<int>(st.reached_t.size()) < reached) st.reached_t.push_back(t);
  } else if (event == "succeeded" || event == "failed") {
    st.result = event;
    st.t_end = t;
    if (event == "failed") {
      st.failure = rd_.String(j, "reason");
      st.failed_waypoint = rd_.Int(j, "waypoint");
    }
  } else if (event == "key") {
    const int met = rd_.Count(j, "met", st.keys.size(), "key orientation(s)", attempt);
    while (static_cast<int>(st.keys_met_t.size()) < met) st.keys_met_t.push_back(t);
  } else {
    rd_.Fail(fmt::format("unknown event '{}'", event));
  }
}

void RecordingParser::Line(const std::string& text, bool last) {
  ++rd_.line;
  if (ended_) rd_.Fail("text after the end line");
  const json j = Parse(text, last);
  if (!j.is_object()) rd_.Fail("not a JSON object");
  const std::string type = rd_.String(j, "type");
  if (rd_.line == 1) return Header(j, type);
  if (type == "episode") {
    if (in_episode_) rd_.Fail("an episode starts before the last one ended");
    RecordedEpisode& ep = r_.episodes.emplace_back();
    ep.index = rd_.Int(j, "episode");
    ep.seed = rd_.Seed(j, "seed");
    in_episode_ = true;
  } else if (type == "end") {
    if (in_episode_) rd_.Fail("the end line comes inside an episode");
    if (rd_.Int(j, "episodes") != static_cast<int>(r_.episodes.size()))
      rd_.Fail(fmt::format("the end line counts {} episodes, the file has {}",
                           rd_.Int(j, "episodes"), r_.episodes.size()));
    ended_ = true;
  } else if (!in_episode_) {
    rd_.Fail(fmt::format("a '{}' line outside an episode", type));
  } else if (type == "frame") {
    r_.episodes.back().frames.push_back(Frame(j));
  } else if (type == "event") {
    Event(j, r_.episodes.back());
  } else if (type == "episode_end") {
    RecordedEpisode& ep = r_.episodes.back();
    const int frames = rd_.Int(j, "frames");
    if (ep.frames.empty()) rd_.Fail("an episode without frames");
    if (frames != static_cast<int>(ep.frames.size()))
      rd_.Fail(fmt::format("the episode counts {} frames, the file has {}", frames,
                           ep.frames.size()));
    ep.end_reason = rd_.String(j, "reason");
    in_episode_ = false;
  } else {
    rd_.Fail(fmt::format("unknown line type '{}'", type));
  }
}

Recording RecordingParser::Finish() {
  if (rd_.line == 0) throw RecordingError(r_.path + ": empty file, not a recording");
  if (!ended_)
    throw RecordingError(fmt::format("{}: truncated: it stops after line {} without the end line "
                                     "(was the recording interrupted?)", r_.path, rd_.line));
  return std::move(r_);
}

// std::getline with a bound: a recording's lines are a few KB, so a line beyond 16 MB is
// refused before it fills the memory (a 900 MB file without a newline was read whole)
bool GetLine(std::istream& in, std::string& line, const std::string& path, int number) {
  constexpr std::size_t kMaxLine = 16u << 20;
  line.clear();
  for (std::istream::int_type c; (c = in.get()) != std::istream::traits_type::eof();) {
    if (c == '\n') return true;
    if (line.size() == kMaxLine)
      throw RecordingError(fmt::format("{}:{}: a line longer than 16 MB: not a recording {}", path,
                                       number, kEdited));
    line.push_back(static_cast<char>(c));
  }
  return !line.empty();
}

}  // namespace

Recording ReadRecording(const std::string& path) {
  try {
    common::CheckRegularFile(path, "the recording", "umv eval --record FILE writes one",
                             common::kStateFileLimit);
  } catch (const common::ConfigError& e) {
    throw RecordingError(e.what());
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RecordingError(path + ": cannot open the recording (check the path; umv eval --record FILE writes one)");
  RecordingParser parser(path);
  std::string text;
  while (GetLine(in, text, path, parser.line() + 1)) {
    try {
      parser.Line(text, in.eof());
    } catch (const json::exception& e) {  // every field is checked first: a last guard
      throw RecordingError(
          fmt::format("{}:{}: unreadable ({}) {}", path, parser.line(), e.what(), kEdited));
    }
  }
  return parser.Finish();
}

}  // namespace rl
