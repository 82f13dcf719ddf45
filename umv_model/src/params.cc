#include "umv_model/params.h"

#include <yaml-cpp/yaml.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace umv {
namespace {

void AddMaterial(std::vector<ParamField>& f, const std::string& prefix,
                 engine::ContactMaterial& m, const std::string& what) {
  f.push_back({prefix + ".mu_longitudinal", &m.mu_longitudinal, nullptr, 0.0, 10.0, "-",
               what + ": Coulomb friction along the rolling direction"});
  f.push_back({prefix + ".mu_lateral", &m.mu_lateral, nullptr, 0.0, 10.0, "-",
               what + ": Coulomb friction sideways (low values let the wheel slide)"});
  f.push_back({prefix + ".stiffness", &m.stiffness, nullptr, 1e2, 1e8, "N/m",
               what + ": normal contact stiffness (soft ERP)"});
  f.push_back({prefix + ".damping", &m.damping, nullptr, 0.0, 1e6, "N s/m",
               what + ": normal contact damping (soft CFM)"});
  f.push_back({prefix + ".lateral_slip", &m.lateral_slip, nullptr, 0.0, 1.0, "m/s per N",
               what + ": force-dependent sideways slip, 0 = off"});
  f.push_back({prefix + ".restitution", &m.restitution, nullptr, 0.0, 1.0, "-",
               what + ": bounce"});
}

void AddPositionActuator(std::vector<ParamField>& f, const std::string& prefix,
                         PositionActuatorParams& a, const std::string& what) {
  f.push_back({prefix + ".kp", &a.kp, nullptr, 0.0, 1e5, "N m/rad", what + ": PD stiffness"});
  f.push_back({prefix + ".kd", &a.kd, nullptr, 1e-3, 1e4, "N m s/rad", what + ": PD damping"});
  f.push_back({prefix + ".torque_limit", &a.torque_limit, nullptr, 0.0, 1e4, "N m",
               what + ": motor torque limit"});
  f.push_back({prefix + ".speed_limit", &a.speed_limit, nullptr, 0.0, 1e3, "rad/s",
               what + ": motor speed limit"});
  f.push_back({prefix + ".lower_limit", &a.lower_limit, nullptr, -3.2, 3.2, "rad",
               what + ": lower joint stop"});
  f.push_back({prefix + ".upper_limit", &a.upper_limit, nullptr, -3.2, 3.2, "rad",
               what + ": upper joint stop"});
  f.push_back({prefix + ".nominal", &a.nominal, nullptr, -3.2, 3.2, "rad",
               what + ": position at reset"});
}

// shortest text that reads back to the same double (lossless save-then-load)
std::string FormatNumber(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? ".nan" : (v > 0 ? ".inf" : "-.inf");
  std::array<char, 32> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), result.ptr);
}

// flattens a YAML map into dotted keys; non-map, non-scalar nodes are errors
void Flatten(const YAML::Node& node, const std::string& prefix, const std::string& origin,
             std::map<std::string, YAML::Node>& out) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = prefix.empty() ? it->first.as<std::string>()
                                           : prefix + "." + it->first.as<std::string>();
    if (it->second.IsMap()) {
      Flatten(it->second, key, origin, out);
    } else if (it->second.IsScalar()) {
      out[key] = it->second;
    } else {
      throw ParamError(origin + ": " + key + ": expected a number or a section, got " +
                       (it->second.IsSequence() ? "a list" : "nothing"));
    }
  }
}

}  // namespace

double UmvParams::TotalMass() const {
  return mass.frame + mass.fork + mass.front_wheel + mass.rear_wheel + mass.boing_lower +
         mass.boing_upper;
}

std::vector<ParamField> ParamFields(UmvParams& p) {
  std::vector<ParamField> f;
  auto& g = p.geometry;
  f.push_back({"geometry.wheel_radius", &g.wheel_radius, nullptr, 0.05, 1.0, "m", "outer tyre radius (rolling radius)"});
  f.push_back({"geometry.tyre_tube_radius", &g.tyre_tube_radius, nullptr, 0.001, 0.2, "m", "torus tube radius of the tyre cross-section"});
  f.push_back({"geometry.wheel_width", &g.wheel_width, nullptr, 0.005, 0.5, "m", "wheel width, for its inertia"});
  f.push_back({"geometry.wheelbase", &g.wheelbase, nullptr, 0.2, 3.0, "m", "axle to axle"});
  f.push_back({"geometry.steering_rake_deg", &g.steering_rake_deg, nullptr, 0.0, 45.0, "deg", "steering axis tilt back from vertical"});
  f.push_back({"geometry.trail", &g.trail, nullptr, -0.2, 0.3, "m", "front contact to where the steering axis meets the ground"});
  f.push_back({"geometry.head_height", &g.head_height, nullptr, 0.1, 2.0, "m", "top of the fork on the steering axis"});
  f.push_back({"geometry.frame_height", &g.frame_height, nullptr, 0.05, 2.0, "m", "height of the frame box centre"});
  f.push_back({"geometry.frame_width", &g.frame_width, nullptr, 0.005, 0.5, "m", "frame box width"});
  f.push_back({"geometry.frame_thickness", &g.frame_thickness, nullptr, 0.005, 0.5, "m", "frame box height"});
  f.push_back({"geometry.boing_pivot_x", &g.boing_pivot_x, nullptr, -1.5, 1.5, "m", "lower-body joint, ahead of the wheelbase midpoint"});
  f.push_back({"geometry.boing_pivot_height", &g.boing_pivot_height, nullptr, 0.1, 2.0, "m", "lower-body joint height above ground"});
  f.push_back({"geometry.lower_link_length", &g.lower_link_length, nullptr, 0.05, 1.0, "m", "lower-body joint to upper-body joint"});
  f.push_back({"geometry.upper_link_com_offset", &g.upper_link_com_offset, nullptr, 0.0, 1.0, "m", "upper-body joint to the upper link's centre of mass"});
  f.push_back({"geometry.boing_fold_angle_deg", &g.boing_fold_angle_deg, nullptr, 0.0, 80.0, "deg", "both boing links' angle to the horizontal at joint angles 0"});
  f.push_back({"geometry.upper_box_length", &g.upper_box_length, nullptr, 0.01, 1.0, "m", "upper link battery box, along the link"});
  f.push_back({"geometry.upper_box_width", &g.upper_box_width, nullptr, 0.01, 1.0, "m", "upper link battery box, sideways"});
  f.push_back({"geometry.upper_box_height", &g.upper_box_height, nullptr, 0.01, 1.0, "m", "upper link battery box, across the link"});
  auto& m = p.mass;
  f.push_back({"mass.frame", &m.frame, nullptr, 0.01, 200.0, "kg", "frame"});
  f.push_back({"mass.fork", &m.fork, nullptr, 0.01, 200.0, "kg", "fork and handlebar"});
  f.push_back({"mass.front_wheel", &m.front_wheel, nullptr, 0.01, 200.0, "kg", "front wheel"});
  f.push_back({"mass.rear_wheel", &m.rear_wheel, nullptr, 0.01, 200.0, "kg", "rear wheel"});
  f.push_back({"mass.boing_lower", &m.boing_lower, nullptr, 0.01, 200.0, "kg", "boing lower link"});
  f.push_back({"mass.boing_upper", &m.boing_upper, nullptr, 0.01, 200.0, "kg", "boing upper link with the batteries"});
  auto& a = p.actuators;
  AddPositionActuator(f, "actuators.upper_body", a.upper_body, "upper-body joint");
  AddPositionActuator(f, "actuators.lower_body", a.lower_body, "lower-body joint");
  AddPositionActuator(f, "actuators.fork", a.fork, "fork (steering) joint");
  f.push_back({"actuators.rear_wheel.kd", &a.rear_wheel.kd, nullptr, 1e-3, 1e4, "N m s/rad", "rear wheel velocity servo gain"});
  f.push_back({"actuators.rear_wheel.torque_limit", &a.rear_wheel.torque_limit, nullptr, 0.0, 1e4, "N m", "rear wheel motor torque limit"});
  f.push_back({"actuators.rear_wheel.speed_limit", &a.rear_wheel.speed_limit, nullptr, 0.0, 1e3, "rad/s", "rear wheel motor speed limit"});
  auto& c = p.contact;
  AddMaterial(f, "contact.front_tyre", c.front_tyre, "front tyre on ground");
  AddMaterial(f, "contact.rear_tyre", c.rear_tyre, "rear tyre on ground");
  AddMaterial(f, "contact.body", c.body, "frame, fork or boing on ground");
  f.push_back({"contact.surface_layer", &c.surface_layer, nullptr, 0.0, 0.1, "m", "penetration allowed before correction"});
  f.push_back({"contact.max_correcting_vel", &c.max_correcting_vel, nullptr, 0.0, 100.0, "m/s", "cap on the penetration-correction speed"});
  auto& s = p.sim;
  f.push_back({"sim.dt", &s.dt, nullptr, 1e-4, 0.02, "s", "physics step"});
  f.push_back({"sim.decimation", nullptr, &s.decimation, 1, 100, "-", "physics steps per policy step"});
  f.push_back({"sim.action_delay_steps", nullptr, &s.action_delay_steps, 0, 1, "-", "policy steps between an action and its effect"});
  f.push_back({"sim.max_linear_speed", &s.max_linear_speed, nullptr, 1.0, 1e4, "m/s", "a body faster than this is a blow-up"});
  f.push_back({"sim.max_angular_speed", &s.max_angular_speed, nullptr, 1.0, 1e5, "rad/s", "a body spinning faster is a blow-up"});
  return f;
}

void ValidateParams(const UmvParams& params, const std::string& origin) {
  UmvParams p = params;
  for (const ParamField& f : ParamFields(p)) {
    const double v = f.real != nullptr ? *f.real : static_cast<double>(*f.integer);
    if (!std::isfinite(v))
      throw ParamError(origin + ": " + f.key + ": must be a finite number, got " +
                       FormatNumber(v));
    if (v < f.min || v > f.max)
      throw ParamError(origin + ": " + f.key + ": " + FormatNumber(v) + " is out of range [" +
                       FormatNumber(f.min) + ", " + FormatNumber(f.max) + "] " + f.unit);
  }
  auto check_joint = [&](const PositionActuatorParams& a, const std::string& key) {
    if (a.lower_limit >= a.upper_limit)
      throw ParamError(origin + ": " + key + ".lower_limit (" + FormatNumber(a.lower_limit) +
                       ") must be below upper_limit (" + FormatNumber(a.upper_limit) + ")");
    if (a.nominal < a.lower_limit || a.nominal > a.upper_limit)
      throw ParamError(origin + ": " + key + ".nominal (" + FormatNumber(a.nominal) +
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
                     FormatNumber(g.wheel_radius) + " m)");
}

UmvParams ParseParams(const std::string& yaml_text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ParamError(origin + ": not valid YAML (line " + std::to_string(e.mark.line + 1) +
                     "): " + e.msg);
  }
  UmvParams p;
  if (root.IsNull()) return p;  // an empty file means all defaults
  if (!root.IsMap())
    throw ParamError(origin + ": expected a map of sections (geometry, mass, actuators, "
                              "contact, sim) at the top level");
  std::map<std::string, YAML::Node> values;
  Flatten(root, "", origin, values);

  std::vector<ParamField> fields = ParamFields(p);
  std::map<std::string, const ParamField*> by_key;
  for (const auto& f : fields) by_key[f.key] = &f;
  for (const auto& [key, node] : values) {
    auto it = by_key.find(key);
    if (it == by_key.end()) {
      // suggest the keys of the same section
      const std::string section = key.substr(0, key.rfind('.') + 1);
      std::string known;
      for (const auto& f : fields)
        if (!section.empty() && f.key.rfind(section, 0) == 0 &&
            f.key.find('.', section.size()) == std::string::npos)
          known += (known.empty() ? "" : ", ") + f.key.substr(section.size());
      throw ParamError(origin + ": " + key + ": unknown key" +
                       (known.empty() ? std::string(" (see umv_model/params/umv.yaml)")
                                      : " (known keys here: " + known + ")"));
    }
    const ParamField& f = *it->second;
    const std::string text = node.Scalar();
    try {
      if (f.real != nullptr) {
        *f.real = node.as<double>();
      } else {
        const double v = node.as<double>();
        if (v != std::floor(v)) throw YAML::BadConversion(node.Mark());
        *f.integer = node.as<int>();
      }
    } catch (const YAML::Exception&) {
      throw ParamError(origin + ": " + key + ": expected " +
                       (f.real != nullptr ? "a number" : "a whole number") + " [" + f.unit +
                       "], got \"" + text + "\"");
    }
  }
  ValidateParams(p, origin);
  return p;
}

UmvParams LoadParams(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw ParamError(path + ": cannot open the parameter file (check the path; the default "
                            "file is umv_model/params/umv.yaml)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return ParseParams(buffer.str(), path);
}

std::string FormatParams(const UmvParams& params) {
  UmvParams p = params;
  std::ostringstream out;
  out << "# UMV parameters. Units in the comments; keys left out keep their defaults.\n";
  std::vector<std::string> open;  // current section path
  for (const ParamField& f : ParamFields(p)) {
    std::vector<std::string> parts;
    std::stringstream ks(f.key);
    for (std::string part; std::getline(ks, part, '.');) parts.push_back(part);
    const std::string leaf = parts.back();
    parts.pop_back();
    std::size_t common = 0;
    while (common < open.size() && common < parts.size() && open[common] == parts[common])
      ++common;
    for (std::size_t d = common; d < parts.size(); ++d) {
      if (d == 0) out << "\n";
      out << std::string(2 * d, ' ') << parts[d] << ":\n";
    }
    open = parts;
    const std::string value =
        f.real != nullptr ? FormatNumber(*f.real) : std::to_string(*f.integer);
    std::string line = std::string(2 * parts.size(), ' ') + leaf + ": " + value;
    if (line.size() < 40) line.resize(40, ' ');
    out << line << " # [" << f.unit << "] " << f.doc << "\n";
  }
  return out.str();
}

void SaveParams(const UmvParams& p, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw ParamError(path + ": cannot write (check the folder exists and is writable)");
    out << FormatParams(p);
    if (!out.flush()) throw ParamError(path + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw ParamError(path + ": cannot rename the temporary file: " + ec.message());
}

}  // namespace umv
