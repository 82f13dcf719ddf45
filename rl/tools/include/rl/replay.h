// umv replay: recorded episodes (rl/recording.h) as one self-contained 3D page (three.js and
// the data inlined; it opens from disk with no network) and as SVG side and top views.
#pragma once

#include <string>
#include <vector>

#include "rl/recording.h"

namespace rl {

struct ReplayOptions {
  /// Which episodes of each recording (their indices); empty: all.
  std::vector<int> episodes;
  /// false: every episode is one trial in the world frame. true: every stunt attempt is one
  /// trial, from `margin_s` before its trigger to `margin_s` after its end, moved into its
  /// trigger frame and its time shifted to 0 at the trigger, so that all attempts share one
  /// guideline (the paper's figure of hardware trajectories).
  bool align = false;
  double margin_s = 1.0;  ///< [s]
  std::string title = "LineRides replay";
};

/// One animated robot of the page: its frames and the stunts to draw, in one frame.
struct ReplayTrial {
  std::string name;     ///< e.g. "runs/a.jsonl episode 0" or "... attempt 1"
  std::string result;   ///< aligned trials: "succeeded", "failed" or ""; else ""
  std::vector<RecordedFrame> frames;
  std::vector<RecordedStunt> stunts;  ///< trigger frame as in the trial's frame
};

/// The trials of `recordings` as `options` select them; throws RecordingError when an
/// episode index does not exist, the recordings describe different robots, or nothing is
/// left to show.
std::vector<ReplayTrial> ReplayTrials(const std::vector<Recording>& recordings,
                                      const ReplayOptions& options);

/// The page: robots (boxes and tyres at their recorded sizes), ground, guidelines with their
/// waypoints (reached ones marked) and key orientations (small axes), realized base paths;
/// play/pause, speed, time slider, camera orbit and follow-the-robot.
std::string ReplayHtml(const std::vector<Recording>& recordings, const std::vector<ReplayTrial>& trials,
                       const ReplayOptions& options);

/// Side (x-z) or top (x-y) SVG view of every stunt attempt of `trials` in its trigger frame
/// over its guideline (the first attempt's); throws RecordingError when no stunt was triggered.
std::string ReplaySvg(const std::vector<ReplayTrial>& trials, bool side, const std::string& title);

}  // namespace rl
