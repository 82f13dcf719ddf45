// The batch comparison report (umv report): LineRides and WASABI-style baseline policies
// evaluated with the same seeds on one stunt, written as a self-contained HTML page with
// SVG figures drawn here (no network needed to view it), plus JSON and CSV.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "rl/evaluation.h"
#include "rl/guideline.h"

namespace rl {

/// One evaluated policy of a report.
struct ReportEntry {
  std::string name;        ///< shown in figures, e.g. "LineRides" or "WASABI 0.06 s"
  std::string method;      ///< "lineride" or "wasabi"
  double interval = 0.0;   ///< the baseline's reference interval [s] (0 for LineRides)
  std::string policy;      ///< policy file
  EvalResult eval;
  /// Training curve from the run's log: (env steps, stunt success rate), smoothed.
  std::vector<std::pair<double, double>> curve;
};

struct Report {
  StuntSpec stunt;
  EvalConfig config;
  std::string command;     ///< the command line that made it
  std::vector<ReportEntry> entries;
};

/// Wilson score interval (95%) of `successes` out of `n`; (0, 1) for n = 0.
std::pair<double, double> WilsonInterval(int successes, int n);
/// The training curve of a run's log.jsonl (stunt_success_rate over env_steps, moving
/// average over `window` iterations); empty when the file is missing or has no such lines.
std::vector<std::pair<double, double>> TrainingCurve(const std::string& log_path, int window = 20);

/// One path of a PathFigure.
struct PathSeries {
  std::vector<Vec3> points;
  std::string color;    ///< SVG colour
  bool dashed = false;  ///< e.g. a failed attempt
  std::string label;    ///< legend entry when not empty
};
/// The figures' colour for series i (a cycle of 8).
const char* SeriesColor(std::size_t i);
/// A standalone SVG figure: the side (x-z) or top (x-y) view of paths over a guideline and its
/// waypoints (grey), metres square, e.g. base paths in the trigger frame.
std::string PathFigure(const std::string& title, bool side, const std::vector<Vec3>& guideline,
                       const std::vector<Vec3>& waypoints, const std::vector<PathSeries>& paths,
                       int width = 420, int height = 300);

std::string ReportJson(const Report& r);
std::string ReportCsv(const Report& r);
std::string ReportHtml(const Report& r);

}  // namespace rl
