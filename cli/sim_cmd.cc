// umv sim: the UMV with scripted controllers (a demo of the physics, no learning).
#include <fmt/core.h>

#include <cmath>
#include <memory>
#include <string>

#include "common/fields.h"
#include "umv_model/params.h"
#include "umv_model/scripted.h"
#include "umv_model/umv.h"
#include "verbs.h"

namespace {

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

// An open-loop boing hop while rolling, roll held by umv::RollHolder.
bool HopScenario(umv::UmvSim& sim, const SimOptions& o, TrajectoryLog& log, double& t) {
  umv::InitialState init;
  init.speed = o.speed;
  sim.Reset(init);
  const umv::RollHolder hold(sim);  // for the rest of the scenario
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
  fmt::print("hop: apex wheel clearance {:.3f} m, base rise {:.3f} m, airborne over {:.2f} m "
             "(started at x = {:.2f} m; roll held by umv::RollHolder)\n",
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

void AddSimCommand(CLI::App& app, int& exit_code) {
  auto* sim_cmd = app.add_subcommand("sim", "Simulate the UMV with scripted controllers (a demo)");
  auto opts = std::make_shared<SimOptions>();
  SimOptions& sim_opts = *opts;  // filled by parse(), read by the callback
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
  sim_cmd->callback([opts, &exit_code] { exit_code = Sim(*opts); });
}
