// umv: the LineRides-CPU command line. Verbs: sim, params, guideline, train, eval, export,
// serve, client, drive.
// Exit codes: 0 success, 1 runtime failure (e.g. a simulation blow-up), 2 bad input
// (unknown option, malformed or out-of-range file).
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "common/fields.h"
#include "rl/distributed.h"
#include "rl/guideline.h"
#include "umv_model/params.h"
#include "umv_model/scripted.h"
#include "umv_model/umv.h"

// verbs registered from their own files; their work runs in CLI11 callbacks inside parse()
void AddExportCommand(CLI::App& app);  // export_cmd.cc
void AddTrainCommand(CLI::App& app);   // train_cmd.cc
void AddEvalCommand(CLI::App& app);    // eval_cmd.cc
void AddReportCommand(CLI::App& app);  // report_cmd.cc
void AddReplayCommand(CLI::App& app);  // replay_cmd.cc
void AddTrajoptCommand(CLI::App& guideline);  // trajopt_cmd.cc
void AddSecurityCommand(CLI::App& app);        // security_cmd.cc
void AddServeCommand(CLI::App& app);   // serve_cmd.cc
void AddDriveCommand(CLI::App& app);   // drive_cmd.cc
void AddClientCommand(CLI::App& app, int& exit_code);  // client_cmd.cc

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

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

// ---- umv sim ------------------------------------------------------------------------------

struct SimOptions {
  std::string params;
  std::string scenario = "demo";
  double seconds = 6.0;
  double speed = 1.5;
  std::string csv;
};

// Writes the trajectory rows atomically at the end.
class TrajectoryLog {
 public:
  explicit TrajectoryLog(std::string path) : path_(std::move(path)) {
    if (!path_.empty()) rows_ = "t,phase,x,y,z,roll,pitch,yaw,speed,front_clearance,rear_clearance\n";
  }
  void Add(double t, const char* phase, const umv::UmvSim& sim) {
    if (path_.empty()) return;
    const umv::Sensors s = sim.ReadSensors();
    const umv::Vec3 rpy = sim.BaseRollPitchYaw();
    rows_ += fmt::format("{:.3f},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}\n",
                         t, phase, s.base_position.x(), s.base_position.y(), s.base_position.z(),
                         rpy.x(), rpy.y(), rpy.z(), s.base_linear_velocity.norm(),
                         sim.front_wheel_state().clearance, sim.rear_wheel_state().clearance);
  }
  void Save() const {
    if (path_.empty()) return;
    common::WriteFileAtomic(path_, rows_);
    fmt::print("trajectory written to {}\n", path_);
  }

 private:
  std::string path_;
  std::string rows_;
};

// Rolls with the steer-into-the-lean controller, weaving left and right.
bool DriveScenario(umv::UmvSim& sim, const SimOptions& o, TrajectoryLog& log, double& t) {
  umv::InitialState init;
  init.speed = o.speed;
  init.roll = 0.05;  // start leaning: the controller has to catch it
  sim.Reset(init);
  umv::BalanceController balance;
  balance.speed = o.speed;
  const double policy_dt = sim.params().sim.dt * sim.params().sim.decimation;
  const int steps = static_cast<int>(o.seconds / policy_dt);
  double max_roll = 0.0;
  for (int i = 0; i < steps; ++i, t += policy_dt) {
    if (sim.PolicyStep(balance.Act(sim)) != engine::StepStatus::kOk) {
      fmt::print(stderr, "drive: simulation blow-up at t = {:.2f} s\n", t);
      return false;
    }
    max_roll = std::max(max_roll, std::abs(sim.BaseRollPitchYaw().x()));
    log.Add(t, "drive", sim);
    if (i % 50 == 0) {
      const umv::Sensors s = sim.ReadSensors();
      fmt::print("drive  t {:5.2f} s  x {:6.2f} m  speed {:4.2f} m/s  roll {:+.3f} rad\n", t,
                 s.base_position.x(), s.base_linear_velocity.norm(), sim.BaseRollPitchYaw().x());
    }
    if (sim.BodyTouchedGround()) {
      fmt::print("drive: the UMV fell at t = {:.2f} s\n", t);
      return false;
    }
  }
  fmt::print("drive: {:.1f} s at {} m/s without a fall, max |roll| {:.3f} rad\n", o.seconds,
             o.speed, max_roll);
  return true;
}

// An open-loop boing hop while rolling, roll held by the test constraint.
bool HopScenario(umv::UmvSim& sim, const SimOptions& o, TrajectoryLog& log, double& t) {
  umv::InitialState init;
  init.speed = o.speed;
  sim.Reset(init);
  sim.SetRollConstraint(true);
  const umv::HopScript hop;
  const double policy_dt = sim.params().sim.dt * sim.params().sim.decimation;
  const double z0 = sim.ReadSensors().base_position.z();
  const double x0 = sim.ReadSensors().base_position.x();
  double apex_clearance = 0.0, apex_rise = 0.0, airborne_from = -1.0, airborne_to = -1.0;
  for (double ht = 0.0; ht < hop.duration() + 0.6; ht += policy_dt, t += policy_dt) {
    const auto targets = hop.Targets(ht, sim.params());
    umv::Action a = sim.NominalAction(o.speed / sim.params().geometry.wheel_radius);
    a[umv::kUpperBody] = targets[0];
    a[umv::kLowerBody] = targets[1];
    if (sim.PolicyStep(a) != engine::StepStatus::kOk) {
      fmt::print(stderr, "hop: simulation blow-up at t = {:.2f} s\n", t);
      return false;
    }
    log.Add(t, "hop", sim);
    const double clearance =
        std::min(sim.front_wheel_state().clearance, sim.rear_wheel_state().clearance);
    const double x = sim.ReadSensors().base_position.x();
    if (clearance > 0.0 && airborne_from < 0) airborne_from = x;
    if (clearance > 0.0) airborne_to = x;
    apex_clearance = std::max(apex_clearance, clearance);
    apex_rise = std::max(apex_rise, sim.ReadSensors().base_position.z() - z0);
  }
  sim.SetRollConstraint(false);
  fmt::print("hop: apex wheel clearance {:.3f} m, base rise {:.3f} m, airborne over {:.2f} m "
             "(started at x = {:.2f} m; roll held by the test constraint)\n",
             apex_clearance, apex_rise, std::max(0.0, airborne_to - airborne_from), x0);
  return true;
}

int Sim(const SimOptions& o) {
  umv::UmvSim sim(umv::LoadParamsOrDefaults(o.params));
  fmt::print("UMV: {:.1f} kg, centre of mass {:.3f} m high, dt {} s, policy every {} steps\n",
             sim.world().TotalMass(), sim.CenterOfMass().z(), sim.params().sim.dt,
             sim.params().sim.decimation);
  TrajectoryLog log(o.csv);
  double t = 0.0;
  bool ok = true;
  if (o.scenario == "drive" || o.scenario == "demo") ok = DriveScenario(sim, o, log, t) && ok;
  if (o.scenario == "hop" || o.scenario == "demo") ok = HopScenario(sim, o, log, t) && ok;
  log.Save();
  if (sim.world().health().blow_ups > 0)
    fmt::print(stderr, "health: {} blow-up(s)\n", sim.world().health().blow_ups);
  return ok ? kExitOk : kExitFailure;
}

}  // namespace

static int Run(int argc, char** argv) {
  CLI::App app{"LineRides-CPU: line-guided stunts for the UMV bicycle robot, on a CPU"};
  app.require_subcommand(1);

  auto* sim_cmd = app.add_subcommand("sim", "Simulate the UMV with scripted controllers (a demo)");
  SimOptions sim_opts;
  sim_cmd->add_option("--params", sim_opts.params, "UMV parameter file (YAML); default: built in")
      ->check(CLI::ExistingFile);
  sim_cmd->add_option("--scenario", sim_opts.scenario,
                      "demo (drive then hop), drive (balance controller), or hop (open-loop)")
      ->check(CLI::IsMember({"demo", "drive", "hop"}))
      ->capture_default_str();
  sim_cmd->add_option("--seconds", sim_opts.seconds, "driving time [s]")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  sim_cmd->add_option("--speed", sim_opts.speed, "forward speed [m/s]")
      ->check(CLI::Range(0.5, 4.0))
      ->capture_default_str();
  sim_cmd->add_option("--csv", sim_opts.csv, "write the base trajectory to this CSV file");

  auto* params_cmd = app.add_subcommand("params", "Check or print UMV parameter files");
  params_cmd->require_subcommand(1);
  std::string check_path, show_path;
  auto* check_cmd = params_cmd->add_subcommand("check", "Validate a parameter file");
  check_cmd->add_option("FILE", check_path, "parameter file (YAML)")->required();
  auto* show_cmd = params_cmd->add_subcommand(
      "show", "Print every parameter with its unit (of FILE, or the defaults)");
  show_cmd->add_option("FILE", show_path, "parameter file (YAML)");

  auto* guideline_cmd =
      app.add_subcommand("guideline", "Check or print stunt files (guidelines, key orientations)");
  guideline_cmd->require_subcommand(1);
  std::vector<std::string> guideline_check_paths;
  std::string guideline_show_path;
  auto* guideline_check_cmd =
      guideline_cmd->add_subcommand("check", "Validate stunt files (see stunts/README.md)");
  guideline_check_cmd->add_option("FILE", guideline_check_paths, "stunt files (YAML)")
      ->required();
  auto* guideline_show_cmd = guideline_cmd->add_subcommand(
      "show", "Print a stunt's waypoints, arc lengths and key orientations");
  guideline_show_cmd->add_option("FILE", guideline_show_path, "stunt file (YAML)")->required();
  AddTrajoptCommand(*guideline_cmd);

  AddExportCommand(app);
  AddTrainCommand(app);
  AddEvalCommand(app);
  AddReportCommand(app);
  AddReplayCommand(app);
  AddServeCommand(app);
  AddSecurityCommand(app);
  AddDriveCommand(app);
  int client_code = kExitOk;
  AddClientCommand(app, client_code);

  // one try for parsing and running: verbs with callbacks throw out of app.parse()
  try {
    app.parse(argc, argv);
    if (*sim_cmd) return Sim(sim_opts);
    if (*check_cmd) return ParamsCheck(check_path);
    if (*show_cmd) return ParamsShow(show_path);
    if (*guideline_check_cmd) return GuidelineCheck(guideline_check_paths);
    if (*guideline_show_cmd) return GuidelineShow(guideline_show_path);
    if (guideline_cmd->got_subcommand("trajopt")) return kExitOk;  // done by its callback
    if (app.got_subcommand("export") || app.got_subcommand("train") || app.got_subcommand("eval") ||
        app.got_subcommand("report") || app.got_subcommand("replay") || app.got_subcommand("security") ||
        app.got_subcommand("serve") || app.got_subcommand("drive"))
      return kExitOk;  // done by their callbacks
    if (app.got_subcommand("client")) return client_code;
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  } catch (const umv::ParamError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    // data-parallel: one rank that cannot go on ends the job, or the others wait forever
    if (rl::Communicator::World().distributed()) rl::Communicator::World().Abort(e.what());
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitFailure;
  }
  return kExitFailure;
}

// Under mpirun (rl/distributed.h) `umv train`, `umv eval` and `umv report` run on every rank
// (training data-parallel, evaluation episodes spread and gathered), rank 0 alone printing
// and writing; any other verb runs on rank 0 alone.
int main(int argc, char** argv) {
  rl::InitDistributed(argc, argv);
  const rl::Communicator& world = rl::Communicator::World();
  int code = kExitOk;
  if (!world.distributed()) {
    code = Run(argc, argv);
  } else {
    const std::string verb = argc >= 2 ? argv[1] : "";
    const bool every_rank = verb == "train" || verb == "eval" || verb == "report";
    if (world.rank() != 0 && every_rank && std::freopen("/dev/null", "w", stdout) == nullptr) return kExitFailure;
    if (world.rank() == 0 || every_rank) code = Run(argc, argv);
  }
  rl::FinalizeDistributed();
  return code;
}
