#include "rl/report.h"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace rl {
namespace {

using Point = std::pair<double, double>;

const char* const kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                               "#8c564b", "#e377c2", "#17becf"};

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

// the hop figures of the paper's text (apex rise, length) for the report's comparison
struct PaperHop {
  double apex, apex_tol, length, length_tol;
};
bool PaperHopOf(const std::string& stunt, PaperHop& out) {
  if (stunt == "MiniHop") out = {0.32, 0.08, 0.50, 0.15};
  else if (stunt == "LargeHop") out = {0.56, 0.10, 0.80, 0.20};
  else return false;
  return true;
}

// the opening of a figure: the svg element, a white background, the title and the y label
// (rotated, centred on the plot's height from top to top + plot_h)
std::string SvgFrame(int w, int h, const std::string& title, const std::string& ylabel, double top,
                     double plot_h) {
  std::string o = fmt::format(
      R"~(<svg class="figure" xmlns="http://www.w3.org/2000/svg" width="{0}" height="{1}" viewBox="0 0 {0} {1}">)~"
      R"~(<rect width="{0}" height="{1}" fill="white"/>)~", w, h);
  o += fmt::format(R"~(<text x="{}" y="18" font-size="14" text-anchor="middle" font-weight="bold">{}</text>)~",
                   w / 2, Escape(title));
  const double mid = top + plot_h / 2;
  o += fmt::format(R"~(<text x="14" y="{0}" font-size="12" text-anchor="middle" transform="rotate(-90 14 {0})">{1}</text>)~",
                   mid, Escape(ylabel));
  return o;
}

// about five round tick values covering [lo, hi]
std::vector<double> Ticks(double lo, double hi) {
  const double span = hi - lo;
  const double raw = span / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) t.push_back(v);
  return t;
}

std::string Num(double v) {
  if (std::abs(v) >= 1e6) return fmt::format("{:g}M", v / 1e6);
  if (std::abs(v - std::round(v)) < 1e-9) return fmt::format("{:.0f}", v);
  return fmt::format("{:.2g}", v);
}

struct Series {
  std::vector<Point> points;
  std::string color;
  bool dashed = false;
  double width = 1.5;
  std::string label;  // legend entry when not empty
  bool markers = false;
};

// axes, ticks, grid and the series of one x-y plot; equal_aspect keeps metres square
class Plot {
 public:
  Plot(std::string title, std::string xlabel, std::string ylabel, int width = 560, int height = 320)
      : title_(std::move(title)), xlabel_(std::move(xlabel)), ylabel_(std::move(ylabel)),
        w_(width), h_(height) {}
  void Add(Series s) { series_.push_back(std::move(s)); }
  void YRange(double lo, double hi) { ylo_ = lo, yhi_ = hi, fixed_y_ = true; }
  void EqualAspect() { equal_ = true; }

  std::string Svg() const {
    double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
    for (const Series& s : series_)
      for (const auto& [x, y] : s.points) {
        xlo = std::min(xlo, x), xhi = std::max(xhi, x);
        ylo = std::min(ylo, y), yhi = std::max(yhi, y);
      }
    if (!std::isfinite(xlo)) xlo = 0, xhi = 1, ylo = 0, yhi = 1;
    if (fixed_y_) ylo = ylo_, yhi = yhi_;
    auto pad = [](double& lo, double& hi) {
      const double d = std::max(hi - lo, 1e-6);
      lo -= 0.05 * d, hi += 0.05 * d;
    };
    pad(xlo, xhi);
    if (!fixed_y_) pad(ylo, yhi);
    const double L = 62, R = 12, T = 28, B = 44;
    const double pw = w_ - L - R, ph = h_ - T - B;
    if (equal_) {  // widen the range that is too short for square metres
      const double sx = pw / (xhi - xlo), sy = ph / (yhi - ylo);
      if (sx > sy) {
        const double c = 0.5 * (xlo + xhi), half = 0.5 * pw / sy;
        xlo = c - half, xhi = c + half;
      } else {
        const double c = 0.5 * (ylo + yhi), half = 0.5 * ph / sx;
        ylo = c - half, yhi = c + half;
      }
    }
    auto X = [&](double x) { return L + (x - xlo) / (xhi - xlo) * pw; };
    auto Y = [&](double y) { return T + (yhi - y) / (yhi - ylo) * ph; };
    std::ostringstream o;
    o << SvgFrame(w_, h_, title_, ylabel_, T, ph);
    for (double t : Ticks(xlo, xhi)) {
      o << fmt::format(R"~(<line x1="{:.1f}" y1="{}" x2="{:.1f}" y2="{}" stroke="#e4e4e4"/>)~", X(t), T, X(t), T + ph);
      o << fmt::format(R"~(<text x="{:.1f}" y="{}" font-size="11" text-anchor="middle">{}</text>)~", X(t), T + ph + 14, Num(t));
    }
    for (double t : Ticks(ylo, yhi)) {
      o << fmt::format(R"~(<line x1="{}" y1="{:.1f}" x2="{}" y2="{:.1f}" stroke="#e4e4e4"/>)~", L, Y(t), L + pw, Y(t));
      o << fmt::format(R"~(<text x="{}" y="{:.1f}" font-size="11" text-anchor="end">{}</text>)~", L - 4, Y(t) + 4, Num(t));
    }
    o << fmt::format(R"~(<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#444"/>)~", L, T, pw, ph);
    o << fmt::format(R"~(<text x="{}" y="{}" font-size="12" text-anchor="middle">{}</text>)~", L + pw / 2, h_ - 8, Escape(xlabel_));
    for (const Series& s : series_) {
      if (s.points.empty()) continue;
      std::string pts;
      for (const auto& [x, y] : s.points) pts += fmt::format("{:.1f},{:.1f} ", X(x), Y(y));
      o << fmt::format(R"~(<polyline fill="none" stroke="{}" stroke-width="{}"{} points="{}"/>)~", s.color,
                       s.width, s.dashed ? R"~( stroke-dasharray="5,3")~" : "", pts);
      if (s.markers)
        for (const auto& [x, y] : s.points)
          o << fmt::format(R"~(<circle cx="{:.1f}" cy="{:.1f}" r="2.5" fill="{}"/>)~", X(x), Y(y), s.color);
    }
    int row = 0;
    for (const Series& s : series_) {
      if (s.label.empty()) continue;
      const double ly = T + 12 + 14 * row++;
      o << fmt::format(R"~(<line x1="{}" y1="{:.1f}" x2="{}" y2="{:.1f}" stroke="{}" stroke-width="2"{}/>)~", L + pw - 150,
                       ly - 4, L + pw - 130, ly - 4, s.color, s.dashed ? R"~( stroke-dasharray="5,3")~" : "");
      o << fmt::format(R"~(<text x="{}" y="{:.1f}" font-size="11">{}</text>)~", L + pw - 126, ly, Escape(s.label));
    }
    o << "</svg>";
    return o.str();
  }

 private:
  std::string title_, xlabel_, ylabel_;
  int w_, h_;
  std::vector<Series> series_;
  double ylo_ = 0, yhi_ = 1;
  bool fixed_y_ = false, equal_ = false;
};

// grouped bars: groups along x, one bar per entry in each group, optional whiskers
std::string BarChart(const std::string& title, const std::string& ylabel,
                     const std::vector<std::string>& groups, const std::vector<std::string>& names,
                     const std::vector<std::vector<double>>& values,  // [entry][group]
                     const std::vector<std::vector<Point>>& whiskers, double ymax) {
  const int w = 560, h = 320;
  const double L = 62, R = 12, T = 28, B = 60;
  const double pw = w - L - R, ph = h - T - B;
  auto Y = [&](double y) { return T + (ymax - y) / ymax * ph; };
  std::ostringstream o;
  o << SvgFrame(w, h, title, ylabel, T, ph);
  for (double t : Ticks(0, ymax)) {
    o << fmt::format(R"~(<line x1="{}" y1="{:.1f}" x2="{}" y2="{:.1f}" stroke="#e4e4e4"/>)~", L, Y(t), L + pw, Y(t));
    o << fmt::format(R"~(<text x="{}" y="{:.1f}" font-size="11" text-anchor="end">{}</text>)~", L - 4, Y(t) + 4, Num(t));
  }
  const double gw = pw / static_cast<double>(groups.size());
  const double bw = 0.8 * gw / static_cast<double>(std::max<std::size_t>(1, names.size()));
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const double gx = L + static_cast<double>(g) * gw + 0.1 * gw;
    o << fmt::format(R"~(<text x="{:.1f}" y="{}" font-size="12" text-anchor="middle">{}</text>)~", L + (static_cast<double>(g) + 0.5) * gw,
                     T + ph + 16, Escape(groups[g]));
    for (std::size_t e = 0; e < names.size(); ++e) {
      const double v = values[e][g];
      const double x = gx + static_cast<double>(e) * bw;
      o << fmt::format(R"~(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="{}"/>)~", x, Y(v), bw * 0.92,
                       std::max(0.0, Y(0) - Y(v)), SeriesColor(e));
      if (!whiskers.empty()) {
        const auto [lo, hi] = whiskers[e][g];
        const double cx = x + bw * 0.46;
        o << fmt::format(R"~(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="black"/>)~", cx, Y(lo), cx, Y(hi));
        for (double yv : {lo, hi})
          o << fmt::format(R"~(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="black"/>)~", cx - 4, Y(yv), cx + 4, Y(yv));
      }
    }
  }
  o << fmt::format(R"~(<line x1="{}" y1="{:.1f}" x2="{}" y2="{:.1f}" stroke="#444"/>)~", L, Y(0), L + pw, Y(0));
  for (std::size_t e = 0; e < names.size(); ++e) {
    const double lx = L + 8 + 130 * static_cast<double>(e % 4), ly = h - 24 + 14 * static_cast<double>(e / 4);
    o << fmt::format(R"~(<rect x="{:.1f}" y="{:.1f}" width="10" height="10" fill="{}"/>)~", lx, ly - 9, SeriesColor(e));
    o << fmt::format(R"~(<text x="{:.1f}" y="{:.1f}" font-size="11">{}</text>)~", lx + 14, ly, Escape(names[e]));
  }
  o << "</svg>";
  return o.str();
}

std::string Fixed(double v, int digits) { return fmt::format("{:.{}f}", v, digits); }

}  // namespace

const char* SeriesColor(std::size_t i) { return kColors[i % (sizeof(kColors) / sizeof(kColors[0]))]; }

std::string PathFigure(const std::string& title, bool side, const std::vector<Vec3>& guideline,
                       const std::vector<Vec3>& waypoints, const std::vector<PathSeries>& paths,
                       int width, int height) {
  Plot p(title, "x forward [m]", side ? "z up [m]" : "y left [m]", width, height);
  p.EqualAspect();
  Series line{{}, "#999999", false, 3.0, "guideline", false};
  for (const Vec3& q : guideline) line.points.emplace_back(q.x(), side ? q.z() : q.y());
  p.Add(line);
  Series marks{{}, "#666666", false, 0.0, "", true};
  for (const Vec3& w : waypoints) marks.points.emplace_back(w.x(), side ? w.z() : w.y());
  p.Add(marks);
  for (const PathSeries& path : paths) {
    Series s{{}, path.color, path.dashed, 1.3, path.label, false};
    for (const Vec3& q : path.points) s.points.emplace_back(q.x(), side ? q.z() : q.y());
    p.Add(s);
  }
  return p.Svg();
}

std::pair<double, double> WilsonInterval(int successes, int n) {
  if (n <= 0) return {0.0, 1.0};
  const double z = 1.959963984540054, p = static_cast<double>(successes) / n;
  const double denom = 1.0 + z * z / n;
  const double center = (p + z * z / (2.0 * n)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / denom;
  return {std::max(0.0, center - half), std::min(1.0, center + half)};
}

std::vector<std::pair<double, double>> TrainingCurve(const std::string& log_path, int window) {
  std::ifstream in(log_path);
  std::vector<double> steps, rate, weight;
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.contains("env_steps") || !j.contains("stunt_success_rate")) continue;
    steps.push_back(j["env_steps"].get<double>());
    rate.push_back(j["stunt_success_rate"].get<double>());
    weight.push_back(j.value("stunts_triggered", 1.0));
  }
  std::vector<std::pair<double, double>> out;
  // moving average weighted by the stunts of each iteration
  for (std::size_t i = 0; i < steps.size(); ++i) {
    double s = 0.0, w = 0.0;
    for (std::size_t k = i + 1 > static_cast<std::size_t>(window) ? i + 1 - window : 0; k <= i; ++k)
      s += rate[k] * weight[k], w += weight[k];
    if (w > 0) out.emplace_back(steps[i], s / w);
  }
  return out;
}

std::string ReportJson(const Report& r) {
  nlohmann::json j;
  j["stunt"] = r.stunt.name;
  j["stunt_file"] = r.stunt.source;
  j["command"] = r.command;
  j["episodes"] = r.config.episodes;
  j["stunts_per_episode"] = r.config.stunts_per_episode;
  j["seed"] = r.config.seed;
  j["randomization"] = r.config.randomize;
  j["policies"] = nlohmann::json::array();
  for (const ReportEntry& e : r.entries) {
    const auto [lo, hi] = WilsonInterval(e.eval.successes, e.eval.attempts);
    nlohmann::json p = nlohmann::json::parse(e.eval.ToJson(e.policy, r.stunt));
    p["name"] = e.name;
    p["method"] = e.method;
    p["interval"] = e.interval;
    p["success_rate_ci95"] = {lo, hi};
    j["policies"].push_back(p);
  }
  return j.dump(2) + "\n";
}

std::string ReportCsv(const Report& r) {
  std::string out =
      "name,method,interval,policy,episodes,attempts,successes,success_rate,ci95_low,ci95_high,"
      "mean_score,score_0,score_1,score_2,score_3,mean_apex_height,mean_airborne_length,"
      "mean_pitch_at_15cm_deg,mean_speed_error,mean_yaw_rate_error,falls\n";
  for (const ReportEntry& e : r.entries) {
    const EvalResult& v = e.eval;
    const auto [lo, hi] = WilsonInterval(v.successes, v.attempts);
    out += fmt::format("{},{},{},{},{},{},{},{:.4f},{:.4f},{:.4f},{:.3f},{},{},{},{},{:.4f},{:.4f},{:.2f},{:.4f},{:.4f},{}\n",
                       e.name, e.method, e.interval, e.policy, v.episodes, v.attempts, v.successes,
                       v.success_rate, lo, hi, v.mean_score, v.score_histogram[0], v.score_histogram[1],
                       v.score_histogram[2], v.score_histogram[3], v.mean_apex_height,
                       v.mean_airborne_length, v.mean_pitch_at_15cm_deg, v.mean_speed_error,
                       v.mean_yaw_rate_error, v.falls);
  }
  return out;
}

namespace {

// the page's head, and what was evaluated how
void HtmlHead(std::ostringstream& o, const Report& r) {
  o << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << Escape(r.stunt.name)
    << ": LineRides vs WASABI-style baseline</title><style>"
       "body{font-family:sans-serif;margin:24px;max-width:1200px}"
       "table{border-collapse:collapse;margin:8px 0 20px}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}"
       "th{background:#f0f0f0}td:first-child{text-align:left}.figs{display:flex;flex-wrap:wrap;gap:12px}"
       "code{background:#f4f4f4;padding:1px 4px}</style></head><body>\n";
  o << "<h1>" << Escape(r.stunt.name) << ": LineRides vs the WASABI-style baseline</h1>\n";
  o << "<p>" << r.config.episodes << " episodes per policy, " << r.config.stunts_per_episode
    << " consecutive stunts each, the same seeds for every policy (evaluation seed " << r.config.seed
    << "), domain randomization " << (r.config.randomize ? "on" : "off")
    << ". Success as for LineRides: every waypoint reached in order within the margin ("
    << Fixed(r.stunt.margin, 2) << " m), every key orientation within its threshold, no fall.</p>\n";
  o << "<p>Made by <code>" << Escape(r.command) << "</code></p>\n";
}

// the summary table and its two charts
void SuccessSection(std::ostringstream& o, const Report& r) {
  std::vector<std::string> names;
  for (const ReportEntry& e : r.entries) names.push_back(e.name);
  o << "<h2>Success</h2><table><tr><th>policy</th><th>method</th><th>interval [s]</th>"
       "<th>attempts</th><th>success rate</th><th>95% CI</th><th>mean score</th>"
       "<th>scores 0/1/2/3</th><th>falls</th></tr>\n";
  std::vector<std::vector<double>> scores, rates;
  std::vector<std::vector<Point>> cis;
  for (const ReportEntry& e : r.entries) {
    const EvalResult& v = e.eval;
    const auto [lo, hi] = WilsonInterval(v.successes, v.attempts);
    o << "<tr><td>" << Escape(e.name) << "</td><td>" << e.method << "</td><td>"
      << (e.method == "wasabi" ? Fixed(e.interval, 3) : "-") << "</td><td>" << v.attempts
      << "</td><td>" << Fixed(100 * v.success_rate, 1) << "%</td><td>" << Fixed(100 * lo, 1) << "-"
      << Fixed(100 * hi, 1) << "%</td><td>" << Fixed(v.mean_score, 2) << "</td><td>"
      << fmt::format("{}/{}/{}/{}", v.score_histogram[0], v.score_histogram[1], v.score_histogram[2],
                     v.score_histogram[3])
      << "</td><td>" << v.falls << "</td></tr>\n";
    std::vector<double> s;
    for (int k = 0; k < 4; ++k)
      s.push_back(v.episodes > 0 ? static_cast<double>(v.score_histogram[static_cast<std::size_t>(k)]) / v.episodes : 0.0);
    scores.push_back(s);
    rates.push_back({v.success_rate});
    cis.push_back({{lo, hi}});
  }
  o << "</table>\n<div class=\"figs\">"
    << BarChart("Score distribution (3 stunts per episode)", "fraction of episodes",
                {"0", "1", "2", "3"}, names, scores, {}, 1.0)
    << BarChart("Success rate per stunt, 95% CI", "success rate", {"all attempts"}, names, rates, cis, 1.0)
    << "</div>\n";
}

// failures by the waypoint they were heading for
void FailureSection(std::ostringstream& o, const Report& r) {
  std::map<int, bool> waypoints;
  for (const ReportEntry& e : r.entries)
    for (const auto& [w, n] : e.eval.failures_by_waypoint) waypoints[w] = true;
  o << "<h2>Failures by the waypoint they were heading for</h2><table><tr><th>policy</th>";
  for (const auto& [w, unused] : waypoints) o << "<th>" << w << "</th>";
  o << "<th>reasons</th></tr>\n";
  for (const ReportEntry& e : r.entries) {
    o << "<tr><td>" << Escape(e.name) << "</td>";
    for (const auto& [w, unused] : waypoints) {
      const auto it = e.eval.failures_by_waypoint.find(w);
      o << "<td>" << (it == e.eval.failures_by_waypoint.end() ? 0 : it->second) << "</td>";
    }
    std::string reasons;
    for (const auto& [why, n] : e.eval.failures) reasons += fmt::format("{} {}; ", why, n);
    o << "<td>" << Escape(reasons) << "</td></tr>\n";
  }
  o << "</table>\n";
}

// base trajectories over the guideline
void TrajectorySection(std::ostringstream& o, const Report& r) {
  o << "<h2>Base trajectories over the guideline (trigger frame)</h2><p>Grey: the guideline "
       "and its waypoints; solid: successful attempts, dashed: failed ones.</p><div class=\"figs\">\n";
  std::vector<Vec3> marks;
  for (const Waypoint& w : r.stunt.waypoints) marks.push_back(w.p);
  for (std::size_t i = 0; i < r.entries.size(); ++i) {
    const ReportEntry& e = r.entries[i];
    std::vector<PathSeries> paths;
    for (const StuntTrajectory& t : e.eval.trajectories) paths.push_back({t.points, SeriesColor(i), !t.success, ""});
    for (const bool side : {true, false})
      o << PathFigure(e.name + (side ? ": side view" : ": top view"), side, r.stunt.dense.points,
                      marks, paths)
        << "\n";
  }
  o << "</div>\n";
}

// key orientations, commanded and realized
void KeyOrientationSection(std::ostringstream& o, const Report& r) {
  o << "<h2>Key orientations: commanded vs realized pitch at 15 cm before landing</h2><table>"
       "<tr><th>policy</th><th>commanded (position keys, pitch)</th><th>realized mean</th>"
       "<th>min</th><th>max</th><th>samples</th></tr>\n";
  std::string commanded;
  for (const KeyOrientation& k : r.stunt.key_orientations)
    if (k.kind == KeyOrientationKind::kPosition)
      commanded += fmt::format("{:.0f} deg at waypoint {}; ", k.rpy_deg.y(), k.waypoint + 1);
  for (const ReportEntry& e : r.entries) {
    const EvalResult& v = e.eval;
    o << "<tr><td>" << Escape(e.name) << "</td><td>" << Escape(commanded.empty() ? "none" : commanded) << "</td>";
    if (v.pitch_samples > 0)
      o << "<td>" << Fixed(v.mean_pitch_at_15cm_deg, 1) << " deg</td><td>" << Fixed(v.min_pitch_at_15cm_deg, 1)
        << "</td><td>" << Fixed(v.max_pitch_at_15cm_deg, 1) << "</td>";
    else
      o << "<td>-</td><td>-</td><td>-</td>";
    o << "<td>" << v.pitch_samples << "</td></tr>\n";
  }
  o << "</table>\n";
}

// hops and driving
void HopSection(std::ostringstream& o, const Report& r) {
  PaperHop paper{};
  const bool hop = PaperHopOf(r.stunt.name, paper);
  o << "<h2>Successful stunts and driving</h2><table><tr><th>policy</th><th>apex rise [m]</th>"
       "<th>airborne length [m]</th><th>duration [s]</th><th>guideline distance mean [m]</th>"
       "<th>speed error [m/s]</th><th>yaw-rate error [rad/s]</th></tr>\n";
  if (hop)
    o << "<tr><td>the paper</td><td>" << Fixed(paper.apex, 2) << " &plusmn; " << Fixed(paper.apex_tol, 2)
      << "</td><td>" << Fixed(paper.length, 2) << " &plusmn; " << Fixed(paper.length_tol, 2)
      << "</td><td>-</td><td>-</td><td>-</td><td>-</td></tr>\n";
  for (const ReportEntry& e : r.entries) {
    const EvalResult& v = e.eval;
    o << "<tr><td>" << Escape(e.name) << "</td><td>" << Fixed(v.mean_apex_height, 3) << "</td><td>"
      << Fixed(v.mean_airborne_length, 3) << "</td><td>" << Fixed(v.mean_duration, 2) << "</td><td>"
      << Fixed(v.mean_guideline_distance, 3) << "</td><td>" << Fixed(v.mean_speed_error, 3) << "</td><td>"
      << Fixed(v.mean_yaw_rate_error, 3) << "</td></tr>\n";
  }
  o << "</table><p>Apex, length and duration are means over successful attempts; driving errors "
       "are mean |measured - commanded| over the driving-mode steps between stunts.</p>\n";
}

// training curves
void TrainingSection(std::ostringstream& o, const Report& r) {
  o << "<h2>Training</h2><div class=\"figs\">";
  Plot curves("Stunt success rate during training", "env steps", "success rate (20-iteration mean)", 700, 340);
  curves.YRange(0.0, 1.0);
  bool any = false;
  for (std::size_t i = 0; i < r.entries.size(); ++i) {
    const ReportEntry& e = r.entries[i];
    if (e.curve.empty()) continue;
    any = true;
    curves.Add({e.curve, SeriesColor(i), false, 1.5, e.name, false});
  }
  if (any) o << curves.Svg();
  else o << "<p>No training logs were found beside the policies.</p>";
  o << "</div>\n";
}

}  // namespace

std::string ReportHtml(const Report& r) {
  std::ostringstream o;
  HtmlHead(o, r);
  SuccessSection(o, r);
  FailureSection(o, r);
  TrajectorySection(o, r);
  KeyOrientationSection(o, r);
  HopSection(o, r);
  TrainingSection(o, r);
  o << "</body></html>\n";
  return o.str();
}

}  // namespace rl
