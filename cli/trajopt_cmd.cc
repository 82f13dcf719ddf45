// umv guideline trajopt: the Backflip guideline by trajectory optimization of the two-mass
// model (trajopt/), with the UMV's masses, written as a point list the stunt format reads
// (type: points), a side-view SVG and the solution as JSON.
#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include "common/fields.h"
#include "rl/report.h"
#include "trajopt/backflip.h"
#include "umv_model/umv.h"

namespace {

// a CSV number, 0 rather than -0
std::string Coordinate(double v) { return fmt::format("{:.5f}", std::abs(v) < 5e-6 ? 0.0 : v); }

struct TrajoptOptions {
  std::string config, params, out, plot, json;
};

// the two-mass model of the UMV: bike (frame, fork, wheels) and boing (both links), their
// masses and centres of mass at the nominal pose, the pitch inertia the two points leave out,
// the range of their distance h over the boing joints' ranges, and the limits of the couple
// on the ground (the lower-body joint's torque) and of the traction (the rear wheel's motor)
void ModelFromUmv(const umv::UmvParams& params, trajopt::BackflipProblem& p) {
  umv::UmvSim sim(params);
  const auto& w = sim.world();
  const auto& b = sim.bodies();
  const std::array lower_ids{b.frame, b.fork, b.front_wheel, b.rear_wheel};
  const std::array upper_ids{b.boing_lower, b.boing_upper};
  auto com_of = [&](const auto& ids, double& mass) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    mass = 0.0;
    for (engine::BodyId id : ids) {
      mass += w.mass(id).mass;
      c += w.mass(id).mass * w.position(id);
    }
    return Eigen::Vector3d(c / mass);
  };
  double m1 = 0.0, m2 = 0.0;
  Eigen::Vector3d lower, upper;
  auto span = [&] {  // the two centres of mass of the current pose, and their distance h
    lower = com_of(lower_ids, m1);
    upper = com_of(upper_ids, m2);
    return std::hypot(upper.x() - lower.x(), upper.z() - lower.z());
  };
  auto& model = p.model;
  const auto& a = params.actuators;
  model.h_min = std::numeric_limits<double>::infinity();
  model.h_max = 0.0;
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 10; ++j) {
      umv::InitialState pose;
      pose.upper_body = a.upper_body.lower_limit + i * 0.1 * (a.upper_body.upper_limit - a.upper_body.lower_limit);
      pose.lower_body = a.lower_body.lower_limit + j * 0.1 * (a.lower_body.upper_limit - a.lower_body.lower_limit);
      sim.Reset(pose);
      const double h = span();
      model.h_min = std::min(model.h_min, h);
      model.h_max = std::max(model.h_max, h);
    }
  sim.Reset();  // the nominal pose
  const double h = span();
  const Eigen::Vector3d com = (m1 * lower + m2 * upper) / (m1 + m2);
  double iyy = 0.0;  // every body's pitch inertia about the robot's centre of mass
  for (engine::BodyId id : {b.frame, b.fork, b.front_wheel, b.rear_wheel, b.boing_lower, b.boing_upper}) {
    const auto m = w.mass(id);
    const Eigen::Matrix3d R = w.rotation(id);
    const Eigen::Vector3d d = w.position(id) - com;
    iyy += (R * m.inertia * R.transpose())(1, 1) + m.mass * (d.x() * d.x() + d.z() * d.z());
  }
  model.m_lower = m1;
  model.m_upper = m2;
  model.inertia = iyy - m1 * m2 / (m1 + m2) * h * h;
  model.wheelbase = params.geometry.wheelbase;
  model.lower_height = lower.z();
  model.tau_max = a.lower_body.torque_limit;  // the boing joint on the frame carries the couple
  model.rw_max = a.rear_wheel.torque_limit / params.geometry.wheel_radius;
  p.h_start = h;
}

void RunTrajopt(const TrajoptOptions& o) {
  trajopt::BackflipProblem p;
  ModelFromUmv(umv::LoadParamsOrDefaults(o.params), p);
  if (!o.config.empty()) trajopt::LoadBackflipProblem(o.config, p);  // validates with the file's name
  const auto& m = p.model;
  fmt::print("two-mass model: bike {:.2f} kg at {:.3f} m, boing {:.2f} kg, h {:.3f} m at the start "
             "(range [{:.3f}, {:.3f}]), own inertia {:.3f} kg m^2, couple up to {:.0f} N m, traction up to "
             "{:.0f} N; start {:.2f} m/s, rotation {:.0f} deg, {} + {} intervals\n",
             m.m_lower, m.lower_height, m.m_upper, p.h_start, m.h_min, m.h_max, m.inertia, m.tau_max, m.rw_max,
             p.speed, p.rotation_deg, p.contact_intervals, p.flight_intervals);
  const trajopt::BackflipSolution s = trajopt::SolveBackflip(p);
  fmt::print("IPOPT: {} after {} iterations, objective {:.4g}, largest constraint violation {:.2e}\n",
             s.status, s.iterations, s.objective, s.max_violation);
  if (!s.success)
    throw std::runtime_error(fmt::format(
        "umv guideline trajopt: IPOPT ended with {}: no guideline written (loosen the bounds in {}, "
        "e.g. t_flight_max, model.hdd_max or model.h_max)",
        s.status, o.config.empty() ? "a settings file (--config)" : o.config));
  fmt::print("ground phase {:.3f} s, flight {:.3f} s\n", s.t_contact, s.t_flight);

  // the base (the bike's mass) relative to where it starts: the guideline
  const Eigen::Vector2d start = trajopt::LowerPosition(m, s.states.front());
  std::vector<rl::Vec3> base, com, boing;
  std::string csv = fmt::format(
      "x,y,z\n# umv guideline trajopt{}: base (bike mass) positions, ground phase {:.3f} s then "
      "flight {:.3f} s, IPOPT {}\n",
      o.config.empty() ? "" : " --config " + o.config, s.t_contact, s.t_flight, s.status);
  double apex = 0.0;
  for (const trajopt::State& st : s.states) {
    const Eigen::Vector2d lo = trajopt::LowerPosition(m, st) - start;
    const Eigen::Vector2d up = trajopt::UpperPosition(m, st) - start;
    const rl::Vec3 q(lo.x(), 0.0, lo.y());
    if (!base.empty() && (q - base.back()).norm() < 1e-6) continue;  // the stunt format refuses repeats
    base.push_back(q);
    com.emplace_back(st[trajopt::kX] - start.x(), 0.0, st[trajopt::kZ] - start.y());
    boing.emplace_back(up.x(), 0.0, up.y());
    apex = std::max(apex, lo.y());
    csv += Coordinate(q.x()) + ",0," + Coordinate(q.z()) + "\n";
  }
  // the run-out: straight on along the ground, so that the stunt ends rolling on both wheels
  const int run_points = static_cast<int>(std::ceil(p.run_out / 0.1));
  const rl::Vec3 landing = base.back();
  for (int k = 1; k <= run_points; ++k) {
    base.push_back(landing + rl::Vec3(p.run_out * k / run_points, 0.0, 0.0));
    csv += Coordinate(base.back().x()) + ",0," + Coordinate(base.back().z()) + "\n";
  }
  fmt::print("base path: {} points, apex {:.3f} m above the start, lands {:.3f} m ahead, then {} m "
             "straight on\n", base.size(), apex, landing.x(), p.run_out);
  common::WriteFileAtomic(o.out, csv);
  fmt::print("written {}\n", o.out);
  if (!o.plot.empty()) {
    std::vector<rl::PathSeries> paths{{com, "#1f77b4", true, "centre of mass"},
                                      {boing, "#d62728", false, "boing mass"}};
    for (std::size_t k = 0; k < boing.size(); k += 4)
      paths.push_back({{base[k], boing[k]}, "#bbbbbb", false, ""});  // the prismatic joint
    common::WriteFileAtomic(o.plot, rl::PathFigure("Backflip by trajectory optimization (two-mass model)",
                                                   true, base, {}, paths, 640, 480));
    fmt::print("written {}\n", o.plot);
  }
  if (!o.json.empty()) {
    nlohmann::json j;
    j["status"] = s.status;
    j["iterations"] = s.iterations;
    j["objective"] = s.objective;
    j["t_contact"] = s.t_contact;
    j["t_flight"] = s.t_flight;
    j["state_names"] = {"x", "z", "xd", "zd", "phi", "phid", "h", "hd"};
    j["control_names"] = {"hdd", "tau", "r_w", "f_z"};
    for (std::size_t k = 0; k < s.states.size(); ++k) {
      j["t"].push_back(s.t[k]);
      j["states"].push_back(std::vector<double>(s.states[k].data(), s.states[k].data() + 8));
      if (k < s.controls.size())
        j["controls"].push_back(std::vector<double>(s.controls[k].data(), s.controls[k].data() + 4));
    }
    common::WriteFileAtomic(o.json, j.dump(1) + "\n");
    fmt::print("written {}\n", o.json);
  }
}

}  // namespace

void AddTrajoptCommand(CLI::App& guideline) {
  auto o = std::make_shared<TrajoptOptions>();
  auto* cmd = guideline.add_subcommand(
      "trajopt", "Backflip guideline by trajectory optimization (two-mass model, IPOPT)");
  cmd->add_option("--out", o->out, "point list for the stunt file (CSV: x,y,z header)")->required();
  cmd->add_option("--config", o->config, "settings (configs/backflip_trajopt.yaml); default: built in")
      ->check(CLI::ExistingFile);
  cmd->add_option("--params", o->params, "UMV parameter file for the masses; default: built in")
      ->check(CLI::ExistingFile);
  cmd->add_option("--plot", o->plot, "side view as SVG: base path, centre of mass, boing, joint");
  cmd->add_option("--json", o->json, "the solution (node times, states, controls) as JSON");
  cmd->callback([o] { RunTrajopt(*o); });
}
