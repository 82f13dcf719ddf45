#include "umv_mjcf.h"

#include <array>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace umv_bench {
namespace {

using engine::BodyId;
using engine::JointId;
using engine::Quat;
using engine::Vec3;

// collision shape of a generated body
enum class Shape { kBox, kWheel };

// one body of the kinematic tree, with the hinge that attaches it to its parent
struct Node {
  const char* name;
  BodyId body;
  int parent;       // index into the node table, -1 for the root
  int hinge;        // index into kMjcfHinges, -1 for the root's free joint
  Shape shape;
  Vec3 box_size;    // full edge lengths, for kBox
  double friction;  // sliding friction of the geom against the ground
};

// limits and gains of one hinge in the generated model
struct HingeSpec {
  JointId joint;
  bool limited = false;
  double lo = 0.0, hi = 0.0;  // [rad]
  double damping = 0.0;       // joint damping [N m s / rad]
};

class Xml {
 public:
  Xml() { out_ << std::setprecision(12); }
  std::ostringstream& out() { return out_; }
  std::string Vec(const Vec3& v) {
    std::ostringstream s;
    s << std::setprecision(12) << v.x() << ' ' << v.y() << ' ' << v.z();
    return s.str();
  }
  // mjcf quaternions are (w, x, y, z)
  std::string Q(const Quat& q) {
    std::ostringstream s;
    s << std::setprecision(12) << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z();
    return s.str();
  }
  std::string Pad(int depth) const { return std::string(static_cast<std::size_t>(2 * depth), ' '); }

 private:
  std::ostringstream out_;
};

}  // namespace

std::string UmvToMjcf(const umv::UmvSim& sim, MjcfTyre tyre) {
  const engine::World& w = sim.world();
  const umv::UmvParams& p = sim.params();
  const umv::UmvBodies& b = sim.bodies();
  const auto& g = p.geometry;
  const auto& a = p.actuators;

  // hinges in kMjcfHinges order; the joint damping is the PD's kd (implicit in MuJoCo's
  // Euler integrator, like ODE's motor CFM in UmvSim)
  auto position_hinge = [&](umv::Actuator act, const umv::PositionActuatorParams& pa) {
    return HingeSpec{sim.joint(act), true, pa.lower_limit, pa.upper_limit, pa.kd};
  };
  const std::array<HingeSpec, 5> hinges = {
      position_hinge(umv::kUpperBody, a.upper_body),
      position_hinge(umv::kLowerBody, a.lower_body),
      position_hinge(umv::kFork, a.fork),
      HingeSpec{sim.joint(umv::kRearWheel)},
      HingeSpec{sim.front_wheel_joint()},
  };

  // box sizes as umv.cc builds them; the frame runs from the rear axle to the steering
  // head and the fork from the front axle to the head
  const Vec3 head = w.HingeAnchor(sim.joint(umv::kFork));
  const Vec3 rear_axle = w.HingeAnchor(sim.joint(umv::kRearWheel));
  const Vec3 front_axle = w.HingeAnchor(sim.front_wheel_joint());
  const double frame_len = (w.rotation(b.frame).transpose() * (head - rear_axle)).x();
  const Vec3 frame_size(frame_len, g.frame_width, g.frame_thickness);
  const Vec3 fork_size(0.04, 0.10, (head - front_axle).norm());
  const Vec3 lower_size(g.lower_link_length, 0.06, 0.06);
  const Vec3 upper_size(g.upper_box_length, g.upper_box_width, g.upper_box_height);
  const double mu_body = p.contact.body.mu_longitudinal;

  // the kinematic tree: parents before children
  const std::vector<Node> nodes = {
      {"frame", b.frame, -1, -1, Shape::kBox, frame_size, mu_body},
      {"fork", b.fork, 0, umv::kFork, Shape::kBox, fork_size, mu_body},
      {"rear_wheel", b.rear_wheel, 0, umv::kRearWheel, Shape::kWheel, Vec3::Zero(),
       p.contact.rear_tyre.mu_longitudinal},
      {"boing_lower", b.boing_lower, 0, umv::kLowerBody, Shape::kBox, lower_size, mu_body},
      {"front_wheel", b.front_wheel, 1, kMjcfFrontWheelHinge, Shape::kWheel, Vec3::Zero(),
       p.contact.front_tyre.mu_longitudinal},
      {"boing_upper", b.boing_upper, 3, umv::kUpperBody, Shape::kBox, upper_size, mu_body},
  };

  Xml x;
  auto& o = x.out();
  const Vec3 gravity = w.config().gravity;
  o << "<mujoco model=\"umv\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "  <option timestep=\"" << p.sim.dt << "\" gravity=\"" << x.Vec(gravity)
    << "\" integrator=\"Euler\" solver=\"Newton\" cone=\"pyramidal\"/>\n";
  // robot geoms collide with the ground only (contype 1 never meets conaffinity 0), and
  // their priority makes a contact use the robot geom's friction; condim 3 = normal and
  // two friction directions, like ODE's pyramid. Contact softness stays MuJoCo's default
  // (solref 0.02 1): ODE's spring-damper is not in acceleration units.
  o << "  <default>\n"
    << "    <geom contype=\"1\" conaffinity=\"0\" condim=\"3\" priority=\"1\"/>\n"
    << "  </default>\n"
    << "  <worldbody>\n"
    << "    <geom name=\"ground\" type=\"plane\" pos=\"0 0 " << w.config().ground_height
    << "\" size=\"0 0 1\" contype=\"0\" conaffinity=\"1\" priority=\"0\"/>\n";

  // one body element, then its children, depth first
  auto emit = [&](auto&& self, std::size_t i, int depth) -> void {
    const Node& n = nodes[i];
    const std::string pad = x.Pad(depth);
    const Vec3 pos = w.position(n.body);
    const Quat q = w.orientation(n.body);
    Vec3 rel_pos = pos;
    Quat rel_q = q;
    if (n.parent >= 0) {
      const BodyId parent = nodes[static_cast<std::size_t>(n.parent)].body;
      const Quat qp_inv = w.orientation(parent).conjugate();
      rel_pos = qp_inv * (pos - w.position(parent));
      rel_q = qp_inv * q;
    }
    o << pad << "<body name=\"" << n.name << "\" pos=\"" << x.Vec(rel_pos) << "\" quat=\""
      << x.Q(rel_q.normalized()) << "\">\n";

    // body origin = centre of mass; inertia about it in body axes
    const engine::MassProperties m = w.mass(n.body);
    const auto& I = m.inertia;
    o << pad << "  <inertial pos=\"0 0 0\" mass=\"" << m.mass << "\" fullinertia=\"" << I(0, 0)
      << ' ' << I(1, 1) << ' ' << I(2, 2) << ' ' << I(0, 1) << ' ' << I(0, 2) << ' ' << I(1, 2)
      << "\"/>\n";

    // the joint to the parent, in the body's own frame; ref = the current angle
    if (n.hinge < 0) {
      o << pad << "  <freejoint name=\"" << kMjcfRootJoint << "\"/>\n";
    } else {
      const HingeSpec& h = hinges[static_cast<std::size_t>(n.hinge)];
      const Quat q_inv = q.conjugate();
      const Vec3 anchor = q_inv * (w.HingeAnchor(h.joint) - pos);
      const Vec3 axis = q_inv * w.HingeAxis(h.joint).normalized();
      o << pad << "  <joint name=\"" << kMjcfHinges[static_cast<std::size_t>(n.hinge)]
        << "\" type=\"hinge\" pos=\"" << x.Vec(anchor) << "\" axis=\"" << x.Vec(axis)
        << "\" ref=\"" << w.HingeAngle(h.joint) << "\" damping=\"" << h.damping << '"';
      if (h.limited) {
        o << " limited=\"true\" range=\"" << h.lo << ' ' << h.hi << '"';
      } else {
        o << " limited=\"false\"";
      }
      o << "/>\n";
    }

    // a wheel is a sphere or an ellipsoid (MjcfTyre): one contact at the lowest point on
    // flat ground, like the engine's analytic torus contact; the axle is the body's y
    o << pad << "  <geom name=\"" << n.name << "_geom\" ";
    if (n.shape == Shape::kBox) {
      o << "type=\"box\" size=\"" << x.Vec(0.5 * n.box_size) << '"';
    } else if (tyre == MjcfTyre::kSphere) {
      o << "type=\"sphere\" size=\"" << g.wheel_radius << '"';
    } else {
      const double R = g.wheel_radius;
      o << "type=\"ellipsoid\" size=\"" << x.Vec(Vec3(R, std::sqrt(g.tyre_tube_radius * R), R))
        << '"';
    }
    o << " friction=\"" << n.friction << " 0.005 0.0001\"/>\n";

    for (std::size_t c = 0; c < nodes.size(); ++c)
      if (nodes[c].parent == static_cast<int>(i)) self(self, c, depth + 1);
    o << pad << "</body>\n";
  };
  emit(emit, 0, 2);
  o << "  </worldbody>\n";

  // actuators in umv::Actuator order: position servos (kp; kd is the joint damping) with
  // the joint range as control range, and the rear wheel's velocity servo (kv = kd)
  auto position = [&](umv::Actuator act, const umv::PositionActuatorParams& pa) {
    o << "    <position name=\"" << kMjcfHinges[act] << "_servo\" joint=\"" << kMjcfHinges[act]
      << "\" kp=\"" << pa.kp << "\" ctrllimited=\"true\" ctrlrange=\"" << pa.lower_limit << ' '
      << pa.upper_limit << "\" forcelimited=\"true\" forcerange=\"" << -pa.torque_limit << ' '
      << pa.torque_limit << "\"/>\n";
  };
  o << "  <actuator>\n";
  position(umv::kUpperBody, a.upper_body);
  position(umv::kLowerBody, a.lower_body);
  position(umv::kFork, a.fork);
  const auto& rw = a.rear_wheel;
  o << "    <velocity name=\"rear_wheel_servo\" joint=\"" << kMjcfHinges[umv::kRearWheel]
    << "\" kv=\"" << rw.kd << "\" ctrllimited=\"true\" ctrlrange=\"" << -rw.speed_limit << ' '
    << rw.speed_limit << "\" forcelimited=\"true\" forcerange=\"" << -rw.torque_limit << ' '
    << rw.torque_limit << "\"/>\n";
  o << "  </actuator>\n"
    << "</mujoco>\n";
  return o.str();
}

MjModelPtr LoadMjcfString(const std::string& xml) {
  // mjVFS holds its file table inline (megabytes): keep it off the stack
  constexpr const char* kName = "umv.xml";
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), kName, static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("LoadMjcfString: cannot make the in-memory MJCF file");
  const int file = mj_findFileVFS(vfs.get(), kName);
  std::memcpy(vfs->filedata[file], xml.data(), xml.size());

  std::array<char, 1000> error{};
  MjModelPtr model(mj_loadXML(kName, vfs.get(), error.data(), static_cast<int>(error.size())));
  mj_deleteVFS(vfs.get());
  if (!model) throw std::runtime_error(std::string("LoadMjcfString: ") + error.data());
  return model;
}

}  // namespace umv_bench
