// umv params and umv guideline: check or print UMV parameter files and stunt files.
#include <fmt/core.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "rl/guideline.h"
#include "umv_model/params.h"
#include "verbs.h"

namespace {

// ---- umv params ---------------------------------------------------------------------------

int ParamsCheck(const std::string& path) {
  const umv::UmvParams p = umv::LoadParams(path);
  fmt::print("{}: ok ({} kg, boing {} kg, wheelbase {} m)\n", path, p.TotalMass(),
             p.mass.boing_lower + p.mass.boing_upper, p.geometry.wheelbase);
  return kExitOk;
}

int ParamsShow(const std::string& path) {
  fmt::print("{}", umv::FormatParams(umv::LoadParamsOrDefaults(path)));
  return kExitOk;
}

// ---- umv guideline -----------------------------------------------------------------------

// Checks every file (a bad one does not stop the others); exit 2 when any is bad.
int GuidelineCheck(const std::vector<std::string>& paths) {
  int code = kExitOk;
  for (const std::string& path : paths) {
    try {
      const rl::StuntSpec s = rl::LoadStunt(path);
      fmt::print("{}: ok ({} waypoints, {:.3f} m, {} key orientations)\n", path,
                 s.waypoints.size(), s.length(), s.key_orientations.size());
      std::fflush(stdout);
      for (const rl::LineAlias& a : rl::FindLineAliases(s))
        fmt::print(stderr,
                   "warning: {}: waypoints {} and {} are {:.3f} m apart and the line enters both "
                   "the same way ({:.0f} degrees apart), then goes on differently ({:.0f} degrees "
                   "apart within {} segments); the actor sees where it is, not how far along the "
                   "line it is, so it cannot tell the two passes apart: move one pass aside "
                   "(see stunts/README.md, \"Passes the policy cannot tell apart\")\n",
                   path, a.first + 1, a.second + 1, a.distance, a.entry_deg, a.split_deg,
                   rl::kLineAliasLookahead);
    } catch (const rl::StuntError& e) {
      std::fflush(stdout);
      fmt::print(stderr, "error: {}\n", e.what());
      code = kExitBadInput;
    }
  }
  return code;
}

int GuidelineShow(const std::string& path) {
  fmt::print("{}", rl::DescribeStunt(rl::LoadStunt(path)));
  return kExitOk;
}
}  // namespace

void AddParamsCommand(CLI::App& app, int& exit_code) {
  auto* params_cmd = app.add_subcommand("params", "Check or print UMV parameter files");
  params_cmd->require_subcommand(1);
  auto check_path = std::make_shared<std::string>(), show_path = std::make_shared<std::string>();
  auto* check_cmd = params_cmd->add_subcommand("check", "Validate a parameter file");
  check_cmd->add_option("FILE", *check_path, "parameter file (YAML)")->required();
  check_cmd->callback([check_path, &exit_code] { exit_code = ParamsCheck(*check_path); });
  auto* show_cmd = params_cmd->add_subcommand(
      "show", "Print every parameter with its unit (of FILE, or the defaults)");
  show_cmd->add_option("FILE", *show_path, "parameter file (YAML)");
  show_cmd->callback([show_path, &exit_code] { exit_code = ParamsShow(*show_path); });
}

void AddGuidelineCommand(CLI::App& app, int& exit_code) {
  auto* guideline_cmd =
      app.add_subcommand("guideline", "Check or print stunt files (guidelines, key orientations)");
  guideline_cmd->require_subcommand(1);
  auto check_paths = std::make_shared<std::vector<std::string>>();
  auto show_path = std::make_shared<std::string>();
  auto* check_cmd = guideline_cmd->add_subcommand("check", "Validate stunt files (see stunts/README.md)");
  check_cmd->add_option("FILE", *check_paths, "stunt files (YAML)")->required();
  check_cmd->callback([check_paths, &exit_code] { exit_code = GuidelineCheck(*check_paths); });
  auto* show_cmd = guideline_cmd->add_subcommand(
      "show", "Print a stunt's waypoints, arc lengths and key orientations");
  show_cmd->add_option("FILE", *show_path, "stunt file (YAML)")->required();
  show_cmd->callback([show_path, &exit_code] { exit_code = GuidelineShow(*show_path); });
  AddTrajoptCommand(*guideline_cmd);
}
