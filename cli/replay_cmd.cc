// umv replay: recorded episodes (umv eval --record, umv serve --record) as a self-contained
// 3D page and SVG side and top views.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <memory>

#include "common/fields.h"
#include "rl/replay.h"

namespace {

struct ReplayCmdOptions {
  std::vector<std::string> files;
  std::string out, side, top;
  rl::ReplayOptions replay;
};

void RunReplay(const ReplayCmdOptions& o) {
  if (o.out.empty() && o.side.empty() && o.top.empty())
    throw common::ConfigError("umv replay: nothing to write: give --out replay.html, --side FILE.svg "
                              "or --top FILE.svg");
  std::vector<rl::Recording> recordings;
  for (const std::string& f : o.files) recordings.push_back(rl::ReadRecording(f));
  const std::vector<rl::ReplayTrial> trials = rl::ReplayTrials(recordings, o.replay);
  // everything is made before anything is written, so a bad input writes nothing
  std::vector<std::pair<std::string, std::string>> outputs;
  if (!o.out.empty()) outputs.emplace_back(o.out, rl::ReplayHtml(recordings, trials, o.replay));
  if (!o.side.empty()) outputs.emplace_back(o.side, rl::ReplaySvg(trials, true, o.replay.title));
  if (!o.top.empty()) outputs.emplace_back(o.top, rl::ReplaySvg(trials, false, o.replay.title));
  std::size_t frames = 0;
  for (const rl::ReplayTrial& t : trials) frames += t.frames.size();
  fmt::print("{} trial(s), {} frames from {} recording(s)\n", trials.size(), frames, recordings.size());
  for (const auto& [path, text] : outputs) {
    common::WriteFileAtomic(path, text);
    fmt::print("written {} ({:.1f} kB)\n", path, static_cast<double>(text.size()) / 1024.0);
  }
}

}  // namespace

void AddReplayCommand(CLI::App& app) {
  auto o = std::make_shared<ReplayCmdOptions>();
  auto* cmd = app.add_subcommand(
      "replay", "Show recorded episodes (umv eval --record) as a 3D page and SVG side/top views");
  cmd->add_option("FILE", o->files, "recordings (several: their trials are overlaid)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "write the 3D page (self-contained HTML) here");
  cmd->add_option("--side", o->side, "write the side view (x-z, trigger frame) as SVG here");
  cmd->add_option("--top", o->top, "write the top view (x-y, trigger frame) as SVG here");
  cmd->add_option("--episodes", o->replay.episodes, "episode indices to show; default: all")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--align", o->replay.align,
                "one trial per stunt attempt, moved into its trigger frame with time 0 at the "
                "trigger, so that attempts overlay on one guideline");
  cmd->add_option("--margin", o->replay.margin_s, "with --align: seconds shown before and after each attempt")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  cmd->add_option("--title", o->replay.title, "page and figure title")->capture_default_str();
  cmd->callback([o] { RunReplay(*o); });
}
