// The strict stunt-file reader (format: stunts/README.md): every key checked, every error
// naming its file, key and fix; and DescribeStunt, what `umv guideline` prints of a stunt.
#include "rl/guideline.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <numbers>
#include <set>
#include <sstream>

namespace rl {
namespace {

using common::FormatNumber;


// a file's defaults (documented in stunts/README.md) are StuntSpec's and KeyOrientation's
// (rl/guideline.h), and these
constexpr int kDefaultSamples = 1000;          // dense Hermite samples
constexpr int kMinWaypoints = 2;
constexpr int kMaxWaypoints = 200;
constexpr double kMaxMagnitude = 1e4;         // [m] or [deg]: the largest number a stunt file holds
constexpr int kMinSamples = 100;
constexpr int kMaxSamples = 100000;
constexpr double kSamePoint = 1e-9;  // [m] consecutive points closer than this repeat

std::string Join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::string FormatVec(const Vec3& v) {
  return "[" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + ", " + FormatNumber(v.z()) + "]";
}

// printf into a std::string (for the listing)
[[gnu::format(printf, 1, 2)]] std::string Printf(const char* format, ...) {
  std::va_list args;
  va_start(args, format);
  std::va_list copy;
  va_copy(copy, args);
  const int size = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  std::string out(static_cast<std::size_t>(std::max(size, 0)) + 1, '\0');
  std::vsnprintf(out.data(), out.size(), format, args);
  va_end(args);
  out.pop_back();
  return out;
}

// a key's and an item's path in the file, for the errors
std::string Child(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
std::string Item(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

// what a node holds, for "expected X, got Y"
std::string Describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "\"" + n.Scalar() + "\"";
}

// Reads one stunt file; every error names the origin and the field path.
class StuntReader {
 public:
  StuntReader(std::string origin, std::string base_dir)
      : origin_(std::move(origin)), base_dir_(std::move(base_dir)) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& what) const {
    throw StuntError(origin_ + ": " + (path.empty() ? "" : path + ": ") + what);
  }

  // unknown and duplicate keys of a map are errors
  void CheckKeys(const YAML::Node& map, const std::string& path,
                 const std::vector<std::string>& known, const std::string& where_listed) const {
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (!it->first.IsScalar()) Fail(path, "keys must be plain words, got " + Describe(it->first));
      const std::string key = it->first.Scalar();
      if (!seen.insert(key).second) Fail(Child(path, key), "duplicate key; keep only one");
      if (std::find(known.begin(), known.end(), key) == known.end())
        Fail(Child(path, key),
             "unknown key (known keys " + where_listed + ": " + Join(known, ", ") + ")");
    }
  }

  void ExpectMap(const YAML::Node& n, const std::string& path, const std::string& example) const {
    if (!n.IsMap()) Fail(path, "expected a map such as " + example + ", got " + Describe(n));
  }

  double Number(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) Fail(path, "expected a number, got " + Describe(n));
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      Fail(path, "expected a number, got " + Describe(n));
    }
    if (!std::isfinite(v)) Fail(path, "must be a finite number, got " + FormatNumber(v));
    // metres and degrees of a stunt: nothing sane is this large, and sums of such numbers
    // (the line's length) would overflow to inf
    if (std::abs(v) > kMaxMagnitude)
      Fail(path, FormatNumber(v) + " is out of range [-1e4, 1e4]");
    return v;
  }

  int WholeNumber(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) Fail(path, "expected a whole number, got " + Describe(n));
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      Fail(path, "expected a whole number, got " + Describe(n));
    }
    if (!std::isfinite(v) || v != std::floor(v) || std::abs(v) > 1e9)
      Fail(path, "expected a whole number, got " + Describe(n));
    return static_cast<int>(v);
  }

  bool Bool(const YAML::Node& n, const std::string& path) const {
    if (n.IsScalar()) {
      try {
        return n.as<bool>();
      } catch (const YAML::Exception&) {
      }
    }
    Fail(path, "expected true or false, got " + Describe(n));
  }

  std::string String(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) Fail(path, "expected a text, got " + Describe(n));
    return n.Scalar();
  }

  // a number in (0, 180] degrees, returned in radians
  double Angle(const YAML::Node& n, const std::string& path, const std::string& meaning) const {
    const double deg = Number(n, path);
    if (deg <= 0.0 || deg > 180.0)
      Fail(path, "must be > 0 and at most 180 [deg] (" + meaning + "), got " + FormatNumber(deg));
    return deg * kDegToRad;
  }

  Vec3 Point(const YAML::Node& n, const std::string& path) const {
    if (!n.IsSequence() || n.size() != 3)
      Fail(path, "expected [x, y, z] (3 numbers), got " +
                     (n.IsSequence() ? "a list of " + std::to_string(n.size()) : Describe(n)));
    return {Number(n[0], Item(path, 0)), Number(n[1], Item(path, 1)), Number(n[2], Item(path, 2))};
  }

  std::vector<Vec3> PointList(const YAML::Node& n, const std::string& path) const {
    if (!n.IsSequence())
      Fail(path, "expected a list of [x, y, z] such as [[0, 0, 0], [1, 0, 0]], got " + Describe(n));
    std::vector<Vec3> out;
    for (std::size_t i = 0; i < n.size(); ++i) out.push_back(Point(n[i], Item(path, i)));
    return out;
  }

  // count, trigger point, zero length, repeats; `where(i)` names point i in errors
  void CheckPoints(const std::vector<Vec3>& pts, const std::string& list_path,
                   const std::function<std::string(std::size_t)>& where) const {
    if (pts.size() < 2)
      Fail(list_path, "needs at least 2 points (the first is the trigger point [0, 0, 0]), got " +
                          std::to_string(pts.size()));
    if (pts[0].norm() > kSamePoint)
      Fail(where(0),
           "the first point must be [0, 0, 0] (the guideline starts where the stunt is "
           "triggered), got " +
               FormatVec(pts[0]) + "; subtract it from every point");
    bool all_same = true;
    for (const Vec3& p : pts) all_same = all_same && (p - pts[0]).norm() <= kSamePoint;
    if (all_same)
      Fail(list_path,
           "the guideline has zero length (every point is [0, 0, 0]); add points "
           "away from the trigger point");
    for (std::size_t i = 1; i < pts.size(); ++i)
      if ((pts[i] - pts[i - 1]).norm() <= kSamePoint)
        Fail(where(i),
             "repeats the point before it (" + FormatVec(pts[i]) + "); remove one of the two");
  }

  // a point-list file: CSV with the header x,y,z, or a YAML list of [x, y, z]
  std::vector<Vec3> PointFile(const std::string& file,
                              std::function<std::string(std::size_t)>& where) const {
    namespace fs = std::filesystem;
    const std::string path_key = "guideline.file";
    const fs::path full =
        fs::path(file).is_absolute() ? fs::path(file) : fs::path(base_dir_) / file;
    const std::string ext = full.extension().string();
    if (ext != ".csv" && ext != ".yaml" && ext != ".yml")
      Fail(path_key, "unknown point-list format \"" + file +
                         "\"; use a .csv file (header x,y,z) or a .yaml list of [x, y, z]");
    std::string text;
    try {
      text = common::ReadFile(full.string(), "the point-list file",
                              "guideline.file is relative to the stunt file's folder",
                              common::kDataFileLimit);
    } catch (const StuntError& e) {
      Fail(path_key, e.what());
    }
    std::vector<Vec3> pts;
    if (ext == ".yaml" || ext == ".yml") {
      YAML::Node root;
      try {
        root = YAML::Load(text);
      } catch (const YAML::Exception& e) {
        Fail(path_key,
             file + ": not valid YAML (line " + std::to_string(e.mark.line + 1) + "): " + e.msg);
      }
      const std::string list = path_key + " (" + file + ")";
      pts = PointList(root, list);
      where = [list](std::size_t i) { return Item(list, i); };
      return pts;
    }
    // csv: skip blank and # lines, header first, then one point per line
    std::vector<int> lines;
    std::istringstream in(text);
    std::string line;
    bool header = false;
    for (int number = 1; std::getline(in, line); ++number) {
      std::string compact;
      for (char c : line)
        if (!std::isspace(static_cast<unsigned char>(c))) compact += c;
      if (compact.empty() || compact[0] == '#') continue;
      const std::string at = path_key + " (" + file + " line " + std::to_string(number) + ")";
      if (!header) {
        if (compact != "x,y,z")
          Fail(at, "the first line must be the header x,y,z, got \"" + line + "\"");
        header = true;
        continue;
      }
      std::vector<std::string> cells;
      std::stringstream cs(compact);
      for (std::string cell; std::getline(cs, cell, ',');) cells.push_back(cell);
      if (compact.back() == ',') cells.push_back("");
      Vec3 p;
      bool ok = cells.size() == 3;
      for (std::size_t k = 0; ok && k < 3; ++k) {
        char* end = nullptr;
        p[static_cast<Eigen::Index>(k)] = std::strtod(cells[k].c_str(), &end);
        ok = !cells[k].empty() && end == cells[k].c_str() + cells[k].size();
      }
      if (!ok) Fail(at, "expected 3 numbers x,y,z [m], got \"" + line + "\"");
      if (!p.allFinite()) Fail(at, "must be finite numbers, got \"" + line + "\"");
      if (p.cwiseAbs().maxCoeff() > kMaxMagnitude)
        Fail(at, "coordinates must be within [-1e4, 1e4] m, got \"" + line + "\"");
      pts.push_back(p);
      lines.push_back(number);
    }
    if (!header) Fail(path_key, file + " is empty; it needs the header x,y,z and the points");
    where = [path_key, file, lines](std::size_t i) {
      return path_key + " (" + file + " line " + std::to_string(lines.at(i)) + ")";
    };
    return pts;
  }

  // a hermite guideline's dense curve: its points, tangents and sample count
  DenseCurve HermiteCurve(const YAML::Node& g, const std::vector<Vec3>& pts) const {
    HermiteChain chain;
    chain.points = pts;
    if (!g["tangents"])
      Fail("guideline.tangents", "missing; give one tangent [dx, dy, dz] per point");
    chain.tangents = PointList(g["tangents"], "guideline.tangents");
    if (chain.tangents.size() != pts.size())
      Fail("guideline.tangents", std::to_string(chain.tangents.size()) + " tangents for " +
                                     std::to_string(pts.size()) +
                                     " points; give one tangent per point");
    int samples = kDefaultSamples;
    if (g["samples"]) {
      samples = WholeNumber(g["samples"], "guideline.samples");
      if (samples < kMinSamples || samples > kMaxSamples)
        Fail("guideline.samples", std::to_string(samples) + " is out of range [" +
                                      std::to_string(kMinSamples) + ", " +
                                      std::to_string(kMaxSamples) + "] (1000 is typical)");
    }
    return SampleHermite(chain, samples);
  }

  // the guideline section: dense curve and waypoints
  void Guideline(const YAML::Node& root, StuntSpec& s) const {
    const YAML::Node g = root["guideline"];
    if (!g) Fail("guideline", "missing; add a guideline section (see stunts/README.md)");
    ExpectMap(g, "guideline", "{type: hermite, points: [...], tangents: [...]}");
    if (!g["type"]) Fail("guideline.type", "missing; give hermite, polyline or points");
    const std::string type = String(g["type"], "guideline.type");
    if (type != "hermite" && type != "polyline" && type != "points")
      Fail("guideline.type", "unknown type \"" + type + "\"; give hermite, polyline or points");
    const std::vector<std::string> known =
        type == "hermite"    ? std::vector<std::string>{"type", "points", "tangents", "samples"}
        : type == "polyline" ? std::vector<std::string>{"type", "points"}
                             : std::vector<std::string>{"type", "points", "file", "resample"};
    CheckKeys(g, "guideline", known, "for type " + type);

    // the points, inline or from a file
    std::vector<Vec3> pts;
    std::string list_path = "guideline.points";
    std::function<std::string(std::size_t)> where = [](std::size_t i) {
      return Item("guideline.points", i);
    };
    if (type == "points" && g["file"]) {
      if (g["points"]) Fail("guideline", "give either points: [...] or file: NAME.csv, not both");
      const std::string file = String(g["file"], "guideline.file");
      list_path = "guideline.file (" + file + ")";
      pts = PointFile(file, where);
    } else {
      if (!g["points"])
        Fail("guideline.points", type == "points"
                                     ? "missing; give points: [[0, 0, 0], ...] or file: NAME.csv"
                                     : "missing; give points: [[0, 0, 0], [x, y, z], ...] [m]");
      pts = PointList(g["points"], "guideline.points");
    }
    CheckPoints(pts, list_path, where);

    // the dense curve
    bool resample = true;
    if (type == "hermite") {
      s.dense = HermiteCurve(g, pts);
    } else {
      s.dense = PolylineCurve(pts);
      if (type == "points" && g["resample"]) resample = Bool(g["resample"], "guideline.resample");
    }

    // the waypoints
    if (resample) {
      if (!root["waypoints"])
        Fail("waypoints", "missing; add e.g. waypoints: 12 (10-20 is typical)");
      const int n = WholeNumber(root["waypoints"], "waypoints");
      if (n < kMinWaypoints || n > kMaxWaypoints)
        Fail("waypoints", std::to_string(n) + " is out of range [" + std::to_string(kMinWaypoints) +
                              ", " + std::to_string(kMaxWaypoints) + "] (10-20 is typical)");
      s.waypoints = ResampleByArcLength(s.dense, n);
    } else {
      if (root["waypoints"])
        Fail("waypoints",
             "not used with resample: false (the points after the first are the "
             "waypoints); remove it or set resample: true");
      const int n = static_cast<int>(pts.size()) - 1;
      if (n < kMinWaypoints || n > kMaxWaypoints)
        Fail(list_path, std::to_string(n) + " points after the first would be the waypoints; " +
                            "give " + std::to_string(kMinWaypoints) + " to " +
                            std::to_string(kMaxWaypoints) + " or set resample: true");
      s.waypoints = WaypointsFromPoints(s.dense);
    }
  }

  // the target orientation of a map: roll_deg/pitch_deg/yaw_deg or quaternion
  void Orientation(const YAML::Node& n, const std::string& path, KeyOrientation& k) const {
    const bool rpy = n["roll_deg"] || n["pitch_deg"] || n["yaw_deg"];
    if (n["quaternion"]) {
      if (rpy) Fail(path, "give either quaternion or roll_deg/pitch_deg/yaw_deg, not both");
      const std::string qp = Child(path, "quaternion");
      const YAML::Node qn = n["quaternion"];
      if (!qn.IsSequence() || qn.size() != 4)
        Fail(qp, "expected [w, x, y, z] (4 numbers), got " +
                     (qn.IsSequence() ? "a list of " + std::to_string(qn.size()) : Describe(qn)));
      const Quat q(Number(qn[0], Item(qp, 0)), Number(qn[1], Item(qp, 1)),
                   Number(qn[2], Item(qp, 2)), Number(qn[3], Item(qp, 3)));
      if (q.norm() < 1e-9)
        Fail(qp,
             "has zero norm; give a rotation [w, x, y, z] ([1, 0, 0, 0] is upright, facing "
             "the heading at the trigger)");
      k.q = q.normalized();
      k.rpy_deg = RollPitchYawDegFromQuat(k.q);
      return;
    }
    if (!rpy)
      Fail(path,
           "needs a target orientation: roll_deg, pitch_deg, yaw_deg (absent ones are 0) "
           "or quaternion: [w, x, y, z]");
    const auto angle = [&](const char* key) {
      return n[key] ? Number(n[key], Child(path, key)) : 0.0;
    };
    k.rpy_deg = Vec3(angle("roll_deg"), angle("pitch_deg"), angle("yaw_deg"));
    k.q = QuatFromRollPitchYawDeg(k.rpy_deg.x(), k.rpy_deg.y(), k.rpy_deg.z());
  }

  // a sequence entry of key_orientations: its orientations share advance and tolerance
  void SequenceEntry(const YAML::Node& entry, const std::string& path, StuntSpec& s) const {
    CheckKeys(entry, path, {"sequence", "advance_deg", "tolerance_deg"}, "for a sequence");
    KeyOrientation proto;
    proto.kind = KeyOrientationKind::kSequence;
    if (entry["advance_deg"])
      proto.advance = Angle(entry["advance_deg"], Child(path, "advance_deg"),
                            "a target is met when the angle to it falls below this");
    if (entry["tolerance_deg"])
      proto.tolerance = Angle(entry["tolerance_deg"], Child(path, "tolerance_deg"),
                              "the angle to the target may grow this much before the "
                              "episode ends");
    const std::string sp = Child(path, "sequence");
    const YAML::Node seq = entry["sequence"];
    if (!seq.IsSequence() || seq.size() == 0)
      Fail(sp,
           "expected a list of orientations such as [{pitch_deg: 90}, {pitch_deg: 180}], "
           "got " +
               (seq.IsSequence() ? std::string("an empty list") : Describe(seq)));
    for (std::size_t j = 0; j < seq.size(); ++j) {
      const std::string op = Item(sp, j);
      ExpectMap(seq[j], op, "{pitch_deg: 90}");
      CheckKeys(seq[j], op, {"roll_deg", "pitch_deg", "yaw_deg", "quaternion"},
                "in a sequence");
      KeyOrientation k = proto;
      Orientation(seq[j], op, k);
      s.key_orientations.push_back(k);
    }
  }

  // the key_orientations list: position-based entries and sequences between them
  void KeyOrientations(const YAML::Node& root, StuntSpec& s) const {
    const YAML::Node list = root["key_orientations"];
    if (!list || list.IsNull()) return;
    if (!list.IsSequence())
      Fail("key_orientations",
           "expected a list such as [{waypoint: 7, pitch_deg: 17}], got " + Describe(list));
    const int n = static_cast<int>(s.waypoints.size());
    std::vector<bool> is_sequence;
    int last_waypoint = 0;
    std::string last_path;
    for (std::size_t e = 0; e < list.size(); ++e) {
      const YAML::Node entry = list[e];
      const std::string path = Item("key_orientations", e);
      ExpectMap(entry, path, "{waypoint: 7, pitch_deg: 17, threshold_deg: 30}");
      if (entry["waypoint"] && entry["sequence"])
        Fail(path, "give either waypoint (position-based) or sequence (sequence-based), not both");
      if (entry["sequence"]) {
        SequenceEntry(entry, path, s);
        is_sequence.push_back(true);
        continue;
      }
      if (!entry["waypoint"])
        Fail(path, "needs waypoint: N (position-based) or sequence: [...] (sequence-based)");
      // a position-based entry
      CheckKeys(entry, path,
                {"waypoint", "roll_deg", "pitch_deg", "yaw_deg", "quaternion", "threshold_deg"},
                "for a position-based key orientation");
      KeyOrientation k;
      k.kind = KeyOrientationKind::kPosition;
      const std::string wp = Child(path, "waypoint");
      const int w = WholeNumber(entry["waypoint"], wp);
      if (w < 1 || w > n)
        Fail(wp, std::to_string(w) + " is out of range [1, " + std::to_string(n) +
                     "] (waypoint 1 is the first after the trigger point, waypoint " +
                     std::to_string(n) + " the last)");
      if (w <= last_waypoint)
        Fail(wp, std::to_string(w) + " must come after waypoint " + std::to_string(last_waypoint) +
                     " of " + last_path +
                     "; list key orientations in the order of their waypoints");
      last_waypoint = w;
      last_path = path;
      k.waypoint = w - 1;
      if (entry["threshold_deg"])
        k.threshold = Angle(entry["threshold_deg"], Child(path, "threshold_deg"),
                            "the episode ends when the angle to the target exceeds this");
      Orientation(entry, path, k);
      s.key_orientations.push_back(k);
      is_sequence.push_back(false);
    }

    // every sequence sits between two position-based entries
    for (std::size_t e = 0; e < is_sequence.size(); ++e) {
      if (!is_sequence[e]) continue;
      const std::string path = Item("key_orientations", e);
      if (e == 0 || is_sequence[e - 1])
        Fail(path,
             "a sequence must come after a position-based key orientation; add one "
             "before it, e.g. {waypoint: 1, pitch_deg: 0}");
      if (e + 1 == is_sequence.size() || is_sequence[e + 1])
        Fail(path,
             "a sequence must be followed by a position-based key orientation; add one "
             "after it, e.g. {waypoint: " +
                 std::to_string(n) + ", pitch_deg: 0}");
    }
  }

  StuntSpec Parse(const std::string& yaml_text) const {
    YAML::Node root;
    try {
      root = YAML::Load(yaml_text);
    } catch (const YAML::Exception& e) {
      Fail("", "not valid YAML (line " + std::to_string(e.mark.line + 1) + "): " + e.msg);
    }
    if (root.IsNull())
      Fail("",
           "the file is empty; a stunt needs name, guideline and waypoints (see "
           "stunts/README.md)");
    if (!root.IsMap())
      Fail("",
           "expected a map of fields (name, guideline, ...) at the top level (see "
           "stunts/README.md)");
    CheckKeys(root, "",
              {"name", "description", "guideline", "waypoints", "margin", "key_orientations"},
              "at the top level");

    // name and description
    StuntSpec s;
    s.source = origin_;
    if (!root["name"]) Fail("name", "missing; add e.g. name: MyHop");
    s.name = String(root["name"], "name");
    const bool word = !s.name.empty() && std::all_of(s.name.begin(), s.name.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
    });
    if (!word)
      Fail("name", "must be one word of letters, digits, '_' or '-' (e.g. MiniHop), got \"" +
                       s.name + "\"");
    if (root["description"]) s.description = String(root["description"], "description");

    Guideline(root, s);

    // margin
    if (root["margin"]) {
      s.margin = Number(root["margin"], "margin");
      if (s.margin <= 0.0 || s.margin > 10.0)
        Fail("margin",
             "must be > 0 and at most 10 [m] (a waypoint counts as reached within this "
             "distance), "
             "got " +
                 FormatNumber(s.margin) + "; 0.3 is the usual value");
    }

    KeyOrientations(root, s);
    return s;
  }

 private:
  std::string origin_;
  std::string base_dir_;
};

}  // namespace

StuntSpec LoadStunt(const std::string& path) {
  const std::string text =
      common::ReadFile(path, "the stunt file", "check the path; the shipped stunts are in stunts/",
                       common::kTextFileLimit);
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return ParseStunt(text, path, dir.empty() ? "." : dir);
}

StuntSpec ParseStunt(const std::string& yaml_text, const std::string& origin,
                     const std::string& base_dir) {
  return StuntReader(origin, base_dir).Parse(yaml_text);
}

std::string DescribeStunt(const StuntSpec& stunt) {
  std::string out = stunt.name + (stunt.description.empty() ? "" : ": " + stunt.description) + "\n";
  if (!stunt.source.empty()) out += "source: " + stunt.source + "\n";

  // summary and extent
  std::size_t sequence = 0;
  for (const auto& k : stunt.key_orientations)
    if (k.kind == KeyOrientationKind::kSequence) ++sequence;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  for (const Vec3& p : stunt.dense.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  out += Printf(
      "guideline: %zu waypoints, %.3f m long, margin %g m, %zu key orientations "
      "(%zu position-based, %zu in sequences)\n",
      stunt.waypoints.size(), stunt.length(), stunt.margin, stunt.key_orientations.size(),
      stunt.key_orientations.size() - sequence, sequence);
  out += Printf(
      "extent [m]: x %.3f to %.3f, y %.3f to %.3f, z %.3f to %.3f (dense curve of %zu "
      "points)\n",
      lo.x(), hi.x(), lo.y(), hi.y(), lo.z(), hi.z(), stunt.dense.points.size());

  // waypoints
  out += "waypoints [m] (trigger frame: x forward, y left, z up; d = arc length):\n";
  out += "     #        x        y        z        d\n";
  for (std::size_t i = 0; i < stunt.waypoints.size(); ++i) {
    const Waypoint& w = stunt.waypoints[i];
    out += Printf("  %4zu %8.3f %8.3f %8.3f %8.3f\n", i + 1, w.p.x(), w.p.y(), w.p.z(), w.d);
  }

  // key orientations
  if (stunt.key_orientations.empty()) return out + "key orientations: none\n";
  out += "key orientations [deg] (roll + right side down, pitch + nose up, yaw + left):\n";
  for (const auto& k : stunt.key_orientations) {
    const std::string rpy =
        Printf("roll %g pitch %g yaw %g", k.rpy_deg.x(), k.rpy_deg.y(), k.rpy_deg.z());
    const std::string q =
        Printf("q [w x y z] = [%.4f, %.4f, %.4f, %.4f]", k.q.w(), k.q.x(), k.q.y(), k.q.z());
    if (k.kind == KeyOrientationKind::kPosition)
      out += Printf("  at waypoint %-3d %s, threshold %g; %s\n", k.waypoint + 1, rpy.c_str(),
                    k.threshold * kRadToDeg, q.c_str());
    else
      out += Printf("  in sequence     %s, advance %g, tolerance %g; %s\n", rpy.c_str(),
                    k.advance * kRadToDeg, k.tolerance * kRadToDeg, q.c_str());
  }
  return out;
}

}  // namespace rl
