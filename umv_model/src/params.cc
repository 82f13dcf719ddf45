#include "umv_model/params.h"

namespace umv {
namespace {

void AddMaterial(common::Fields& f, const std::string& prefix,
                 engine::ContactMaterial& m, const std::string& what) {
  f.push_back({prefix + ".mu_longitudinal", &m.mu_longitudinal, 0.0, 10.0, "-",
               what + ": Coulomb friction along the rolling direction"});
  f.push_back({prefix + ".mu_lateral", &m.mu_lateral, 0.0, 10.0, "-",
               what + ": Coulomb friction sideways (low values let the wheel slide)"});
  f.push_back({prefix + ".stiffness", &m.stiffness, 1e2, 1e8, "N/m",
               what + ": normal contact stiffness (soft ERP)"});
  f.push_back({prefix + ".damping", &m.damping, 0.0, 1e6, "N s/m",
               what + ": normal contact damping (soft CFM)"});
  f.push_back({prefix + ".lateral_slip", &m.lateral_slip, 0.0, 1.0, "m/s per N",
               what + ": force-dependent sideways slip, 0 = off"});
  f.push_back({prefix + ".restitution", &m.restitution, 0.0, 1.0, "-",
               what + ": bounce"});
}

void AddPositionActuator(common::Fields& f, const std::string& prefix,
                         PositionActuatorParams& a, const std::string& what) {
  f.push_back({prefix + ".kp", &a.kp, 0.0, 1e5, "N m/rad", what + ": PD stiffness"});
  f.push_back({prefix + ".kd", &a.kd, 1e-3, 1e4, "N m s/rad", what + ": PD damping"});
  f.push_back({prefix + ".torque_limit", &a.torque_limit, 0.0, 1e4, "N m",
               what + ": motor torque limit"});
  f.push_back({prefix + ".speed_limit", &a.speed_limit, 0.0, 1e3, "rad/s",
               what + ": motor speed limit"});
  f.push_back({prefix + ".lower_limit", &a.lower_limit, -3.2, 3.2, "rad",
               what + ": lower joint stop"});
  f.push_back({prefix + ".upper_limit", &a.upper_limit, -3.2, 3.2, "rad",
               what + ": upper joint stop"});
  f.push_back({prefix + ".nominal", &a.nominal, -3.2, 3.2, "rad",
               what + ": position at reset"});
}

}  // namespace

double UmvParams::TotalMass() const {
  return mass.frame + mass.fork + mass.front_wheel + mass.rear_wheel + mass.boing_lower +
         mass.boing_upper;
}

common::Fields ParamFields(UmvParams& p) {
  common::Fields f;
  auto& g = p.geometry;
  f.push_back({"geometry.wheel_radius", &g.wheel_radius, 0.05, 1.0, "m", "outer tyre radius (rolling radius)"});
  f.push_back({"geometry.tyre_tube_radius", &g.tyre_tube_radius, 0.001, 0.2, "m", "torus tube radius of the tyre cross-section"});
  f.push_back({"geometry.wheel_width", &g.wheel_width, 0.005, 0.5, "m", "wheel width, for its inertia"});
  f.push_back({"geometry.wheelbase", &g.wheelbase, 0.2, 3.0, "m", "axle to axle"});
  f.push_back({"geometry.steering_rake_deg", &g.steering_rake_deg, 0.0, 45.0, "deg", "steering axis tilt back from vertical"});
  f.push_back({"geometry.trail", &g.trail, -0.2, 0.3, "m", "front contact to where the steering axis meets the ground"});
  f.push_back({"geometry.head_height", &g.head_height, 0.1, 2.0, "m", "top of the fork on the steering axis"});
  f.push_back({"geometry.frame_height", &g.frame_height, 0.05, 2.0, "m", "height of the frame box centre"});
  f.push_back({"geometry.frame_width", &g.frame_width, 0.005, 0.5, "m", "frame box width"});
  f.push_back({"geometry.frame_thickness", &g.frame_thickness, 0.005, 0.5, "m", "frame box height"});
  f.push_back({"geometry.boing_pivot_x", &g.boing_pivot_x, -1.5, 1.5, "m", "lower-body joint, ahead of the wheelbase midpoint"});
  f.push_back({"geometry.boing_pivot_height", &g.boing_pivot_height, 0.1, 2.0, "m", "lower-body joint height above ground"});
  f.push_back({"geometry.lower_link_length", &g.lower_link_length, 0.05, 1.0, "m", "lower-body joint to upper-body joint"});
  f.push_back({"geometry.upper_link_com_offset", &g.upper_link_com_offset, 0.0, 1.0, "m", "upper-body joint to the upper link's centre of mass"});
  f.push_back({"geometry.boing_fold_angle_deg", &g.boing_fold_angle_deg, 0.0, 80.0, "deg", "both boing links' angle to the horizontal at joint angles 0"});
  f.push_back({"geometry.upper_box_length", &g.upper_box_length, 0.01, 1.0, "m", "upper link battery box, along the link"});
  f.push_back({"geometry.upper_box_width", &g.upper_box_width, 0.01, 1.0, "m", "upper link battery box, sideways"});
  f.push_back({"geometry.upper_box_height", &g.upper_box_height, 0.01, 1.0, "m", "upper link battery box, across the link"});
  auto& m = p.mass;
  f.push_back({"mass.frame", &m.frame, 0.01, 200.0, "kg", "frame"});
  f.push_back({"mass.fork", &m.fork, 0.01, 200.0, "kg", "fork and handlebar"});
  f.push_back({"mass.front_wheel", &m.front_wheel, 0.01, 200.0, "kg", "front wheel"});
  f.push_back({"mass.rear_wheel", &m.rear_wheel, 0.01, 200.0, "kg", "rear wheel"});
  f.push_back({"mass.boing_lower", &m.boing_lower, 0.01, 200.0, "kg", "boing lower link"});
  f.push_back({"mass.boing_upper", &m.boing_upper, 0.01, 200.0, "kg", "boing upper link with the batteries"});
  auto& a = p.actuators;
  AddPositionActuator(f, "actuators.upper_body", a.upper_body, "upper-body joint");
  AddPositionActuator(f, "actuators.lower_body", a.lower_body, "lower-body joint");
  AddPositionActuator(f, "actuators.fork", a.fork, "fork (steering) joint");
  f.push_back({"actuators.rear_wheel.kd", &a.rear_wheel.kd, 1e-3, 1e4, "N m s/rad", "rear wheel velocity servo gain"});
  f.push_back({"actuators.rear_wheel.torque_limit", &a.rear_wheel.torque_limit, 0.0, 1e4, "N m", "rear wheel motor torque limit"});
  f.push_back({"actuators.rear_wheel.speed_limit", &a.rear_wheel.speed_limit, 0.0, 1e3, "rad/s", "rear wheel motor speed limit"});
  auto& c = p.contact;
  AddMaterial(f, "contact.front_tyre", c.front_tyre, "front tyre on ground");
  AddMaterial(f, "contact.rear_tyre", c.rear_tyre, "rear tyre on ground");
  AddMaterial(f, "contact.body", c.body, "frame, fork or boing on ground");
  f.push_back({"contact.surface_layer", &c.surface_layer, 0.0, 0.1, "m", "penetration allowed before correction"});
  f.push_back({"contact.max_correcting_vel", &c.max_correcting_vel, 0.0, 100.0, "m/s", "cap on the penetration-correction speed"});
  auto& s = p.sim;
  f.push_back({"sim.dt", &s.dt, 1e-4, 0.02, "s", "physics step"});
  f.push_back({"sim.decimation", &s.decimation, 1, 100, "-", "physics steps per policy step"});
  f.push_back({"sim.action_delay_steps", &s.action_delay_steps, 0, 1, "-", "policy steps between an action and its effect"});
  f.push_back({"sim.max_linear_speed", &s.max_linear_speed, 1.0, 1e4, "m/s", "a body faster than this is a blow-up"});
  f.push_back({"sim.max_angular_speed", &s.max_angular_speed, 1.0, 1e5, "rad/s", "a body spinning faster is a blow-up"});
  return f;
}

void ValidateParams(const UmvParams& params, const std::string& origin) {
  UmvParams p = params;
  common::CheckFieldRanges(ParamFields(p), origin);
  auto check_joint = [&](const PositionActuatorParams& a, const std::string& key) {
    if (a.lower_limit >= a.upper_limit)
      throw ParamError(origin + ": " + key + ".lower_limit (" + common::FormatNumber(a.lower_limit) +
                       ") must be below upper_limit (" + common::FormatNumber(a.upper_limit) + ")");
    if (a.nominal < a.lower_limit || a.nominal > a.upper_limit)
      throw ParamError(origin + ": " + key + ".nominal (" + common::FormatNumber(a.nominal) +
                       ") must lie between lower_limit and upper_limit");
  };
  check_joint(p.actuators.upper_body, "actuators.upper_body");
  check_joint(p.actuators.lower_body, "actuators.lower_body");
  check_joint(p.actuators.fork, "actuators.fork");
  const auto& g = p.geometry;
  if (g.tyre_tube_radius >= g.wheel_radius)
    throw ParamError(origin + ": geometry.tyre_tube_radius must be smaller than wheel_radius");
  if (g.head_height <= g.wheel_radius)
    throw ParamError(origin + ": geometry.head_height must be above the wheel centre (" +
                     common::FormatNumber(g.wheel_radius) + " m)");
}

UmvParams ParseParams(const std::string& yaml_text, const std::string& origin) {
  UmvParams p;
  common::ParseFields(yaml_text, ParamFields(p), origin, "umv_model/params/umv.yaml");
  ValidateParams(p, origin);
  return p;
}

UmvParams LoadParams(const std::string& path) {
  return ParseParams(common::ReadFile(path, "the parameter file",
                                      "check the path; the default file is "
                                      "umv_model/params/umv.yaml",
                                      common::kTextFileLimit),
                     path);
}

UmvParams LoadParamsOrDefaults(const std::string& path) {
  return path.empty() ? UmvParams{} : LoadParams(path);
}

std::string FormatParams(const UmvParams& params) {
  UmvParams p = params;
  return common::FormatFields(
      ParamFields(p), "# UMV parameters. Units in the comments; keys left out keep their defaults.\n");
}

void SaveParams(const UmvParams& p, const std::string& path) {
  common::WriteFileAtomic(path, FormatParams(p));
}

}  // namespace umv
