#include "rl/replay.h"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <string_view>

#include "rl/report.h"

namespace rl {
namespace assets {
extern const std::string_view kThreeJs;     // three.module.min.js (web/package-lock.json)
extern const std::string_view kReplayPage;  // web/replay.html
}  // namespace assets

namespace {

using nlohmann::json;

// v to `per` steps per unit; the division gives the double nearest the decimal, which JSON
// then writes short
double Round(double v, double per) { return std::round(v * per) / per; }

json Point(const Vec3& p) { return {Round(p.x(), 1e5), Round(p.y(), 1e5), Round(p.z(), 1e5)}; }

void Replace(std::string& text, const std::string& marker, std::string_view with) {
  const auto at = text.find(marker);
  if (at == std::string::npos)
    throw std::logic_error("replay page template: marker " + marker + " is missing");
  text.replace(at, marker.size(), with);
}

// text that may sit inside a <script> element: "</" and "<!--" cannot end or confuse it
std::string ScriptSafe(std::string s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<' && i + 1 < s.size() && (s[i + 1] == '/' || s[i + 1] == '!')) {
      out += "\\u003c";  // valid in JSON strings, the only place '<' occurs in our JSON
      continue;
    }
    out += s[i];
  }
  return out;
}

}  // namespace

std::vector<ReplayTrial> ReplayTrials(const std::vector<Recording>& recordings,
                                      const ReplayOptions& options) {
  std::vector<ReplayTrial> trials;
  const Recording& first = recordings.front();
  for (const Recording& r : recordings) {
    if (r.bodies.size() != first.bodies.size() || r.joints.size() != first.joints.size())
      throw RecordingError(fmt::format("{} and {} record different robots ({} and {} bodies): "
                                       "replay them on separate pages",
                                       first.path, r.path, first.bodies.size(), r.bodies.size()));
    for (int want : options.episodes)
      if (std::none_of(r.episodes.begin(), r.episodes.end(),
                       [&](const RecordedEpisode& e) { return e.index == want; }))
        throw RecordingError(fmt::format("{}: has no episode {} (it has {}; see --episodes)", r.path,
                                         want, r.episodes.size()));
    for (const RecordedEpisode& e : r.episodes) {
      if (!options.episodes.empty() &&
          std::find(options.episodes.begin(), options.episodes.end(), e.index) == options.episodes.end())
        continue;
      const std::string name = fmt::format("{} episode {}", r.path, e.index);
      if (!options.align) {
        trials.push_back({name, "", e.frames, e.stunts});
        continue;
      }
      for (const RecordedStunt& s : e.stunts) {
        const double end = s.t_end >= 0.0 ? s.t_end : e.frames.back().t;
        ReplayTrial t{fmt::format("{} attempt {}", name, s.attempt), s.result, {}, {s}};
        RecordedStunt& st = t.stunts.front();
        st.trigger_position = Vec3::Zero();
        st.trigger_yaw = 0.0;
        auto shift = [&](double& v) { v -= s.t_trigger; };
        shift(st.t_trigger);
        if (st.t_end >= 0.0) shift(st.t_end);
        for (double& v : st.reached_t) shift(v);
        for (double& v : st.keys_met_t) shift(v);
        for (const RecordedFrame& fr : e.frames) {
          if (fr.t < s.t_trigger - options.margin_s - 1e-9 || fr.t > end + options.margin_s + 1e-9) continue;
          RecordedFrame g = fr;
          g.t -= s.t_trigger;
          for (BodyPose& b : g.bodies) b = {s.ToTrigger(b.position), s.ToTrigger(b.orientation)};
          t.frames.push_back(std::move(g));
        }
        trials.push_back(std::move(t));
      }
    }
  }
  if (trials.empty())
    throw RecordingError(options.align ? "nothing to replay: no stunt was triggered in the selected "
                                         "episodes (leave out --align to see the driving)"
                                       : "nothing to replay: the recordings hold no episode");
  return trials;
}

std::string ReplayHtml(const std::vector<Recording>& recordings, const std::vector<ReplayTrial>& trials,
                       const ReplayOptions& options) {
  const Recording& first = recordings.front();
  json d;
  d["title"] = options.title;
  d["aligned"] = options.align;
  d["dt"] = first.policy_dt;
  d["sources"] = json::array();
  for (const Recording& r : recordings) d["sources"].push_back({{"path", r.path}, {"source", r.source}});
  d["bodies"] = json::array();
  for (const BodyShape& b : first.bodies)
    d["bodies"].push_back({{"name", b.name}, {"shape", b.wheel ? "wheel" : "box"},
                           {"size", {b.size.x(), b.size.y(), b.size.z()}}});
  d["joints"] = first.joints;
  d["trials"] = json::array();
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const ReplayTrial& t = trials[i];
    json j;
    j["name"] = t.name;
    j["result"] = t.result;
    j["color"] = SeriesColor(i);
    json times = json::array(), poses = json::array(), modes = json::array(), waypoints = json::array(),
         attempts = json::array();
    for (const RecordedFrame& f : t.frames) {
      times.push_back(Round(f.t, 1e4));
      modes.push_back(f.mode);
      attempts.push_back(f.attempt);
      waypoints.push_back(f.waypoint);
      for (const BodyPose& b : f.bodies) {
        for (int k = 0; k < 3; ++k) poses.push_back(Round(b.position[k], 1e5));
        // three.js order: x, y, z, w
        for (double c : {b.orientation.x(), b.orientation.y(), b.orientation.z(), b.orientation.w()})
          poses.push_back(Round(c, 1e6));
      }
    }
    j["t"] = times;
    j["poses"] = poses;
    j["mode"] = modes;
    j["attempt"] = attempts;
    j["waypoint"] = waypoints;
    j["stunts"] = json::array();
    for (const RecordedStunt& s : t.stunts) {
      json st;
      st["name"] = s.name;
      st["attempt"] = s.attempt;
      st["result"] = s.result;
      st["failure"] = s.failure;
      st["failed_waypoint"] = s.failed_waypoint;
      st["t_trigger"] = s.t_trigger;
      st["t_end"] = s.t_end;
      st["margin"] = s.margin;
      st["guideline"] = json::array();
      for (const Vec3& p : s.guideline) st["guideline"].push_back(Point(s.ToWorld(p)));
      st["waypoints"] = json::array();
      for (const Vec3& p : s.waypoints) st["waypoints"].push_back(Point(s.ToWorld(p)));
      st["reached_t"] = s.reached_t;
      st["keys"] = json::array();
      for (std::size_t k = 0; k < s.keys.size(); ++k) {
        const RecordedStunt::Key& key = s.keys[k];
        if (key.waypoint < 0 || key.waypoint >= static_cast<int>(s.waypoints.size())) continue;
        const Quat q = s.ToWorld(key.q);
        st["keys"].push_back({{"p", Point(s.ToWorld(s.waypoints[static_cast<std::size_t>(key.waypoint)]))},
                              {"q", {q.x(), q.y(), q.z(), q.w()}},
                              {"met_t", k < s.keys_met_t.size() ? json(s.keys_met_t[k]) : json(nullptr)}});
      }
      j["stunts"].push_back(st);
    }
    d["trials"].push_back(j);
  }
  std::string page(assets::kReplayPage);
  // the data sits before three.js in the template, so its marker is found first
  Replace(page, "@UMV_DATA@", ScriptSafe(d.dump()));
  if (assets::kThreeJs.find("</script") != std::string_view::npos ||
      assets::kThreeJs.find("<!--") != std::string_view::npos)
    throw std::logic_error("the embedded three.js holds </script or <!--: it cannot be inlined as is");
  Replace(page, "@UMV_THREE@", assets::kThreeJs);
  return page;
}

std::string ReplaySvg(const std::vector<ReplayTrial>& trials, bool side, const std::string& title) {
  const RecordedStunt* guide = nullptr;
  std::vector<PathSeries> paths;
  for (const ReplayTrial& t : trials)
    for (const RecordedStunt& s : t.stunts) {
      if (!guide) guide = &s;
      const double end = s.t_end >= 0.0 ? s.t_end : t.frames.back().t;
      PathSeries p;
      p.color = SeriesColor(paths.size());
      p.dashed = s.result != "succeeded";
      for (const RecordedFrame& fr : t.frames)
        if (fr.t >= s.t_trigger - 1e-9 && fr.t <= end + 1e-9) p.points.push_back(s.ToTrigger(fr.bodies.front().position));
      paths.push_back(std::move(p));
    }
  if (!guide)
    throw RecordingError("no stunt was triggered in the selected episodes: the side and top views "
                         "show attempts in their trigger frame");
  return PathFigure(title + (side ? ": side view" : ": top view"), side, guide->guideline,
                    guide->waypoints, paths, 640, 420);
}

}  // namespace rl
