// Private state of engine::World, shared by its source files (world.cc: bodies, geoms,
// wheels, materials; world_joints.cc: joints and motors; world_step.cc: contacts, stepping
// and snapshots). Not installed: nothing outside engine/src includes it.
#pragma once

#include <ode/ode.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "engine/world.h"

namespace engine {
namespace detail {

// Each stepping thread gets its ODE data lazily.
inline void EnsureThreadData() {
  thread_local const bool allocated = dAllocateODEDataForThread(dAllocateMaskAll) != 0;
  (void)allocated;
}

inline Vec3 ToVec3(const dReal* v) { return Vec3(v[0], v[1], v[2]); }

inline bool Finite3(const dReal* v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// Sets a body's quaternion to exactly these bits, and its rotation matrix to ODE's of them,
// as a step leaves them. dBodySetQuaternion alone normalises, and a stepped quaternion need
// not be a fixed point of that normalisation (the check below rounds its q . q in another
// order than ODE does), so the values are written back into the body after it.
inline void SetExactQuaternion(dBodyID body, const dReal* q) {
  dBodySetQuaternion(body, q);  // (also marks the body's geoms moved)
  auto* live_q = const_cast<dReal*>(dBodyGetQuaternion(body));
  std::copy(q, q + 4, live_q);
  dQtoR(live_q, const_cast<dReal*>(dBodyGetRotation(body)));
}

// Sets a body's quaternion so that setting it again changes no bit. ODE normalises on
// every set, and normalising a unit quaternion can move its last bit; iterating reaches a
// fixed point.
inline void SetCanonicalQuaternion(dBodyID body, const dReal* q_in) {
  // already a fixed point when ODE's normalisation would scale by exactly 1 (its
  // dNormalize4 multiplies by 1/sqrt(q . q)): nothing to do
  const dReal l = q_in[0] * q_in[0] + q_in[1] * q_in[1] + q_in[2] * q_in[2] + q_in[3] * q_in[3];
  if (dReal(1) / std::sqrt(l) == dReal(1) && dBodyGetQuaternion(body) == q_in) return;
  dQuaternion q = {q_in[0], q_in[1], q_in[2], q_in[3]};
  for (int k = 0; k < 8; ++k) {
    dBodySetQuaternion(body, q);
    const dReal* now = dBodyGetQuaternion(body);
    if (now[0] == q[0] && now[1] == q[1] && now[2] == q[2] && now[3] == q[3]) return;
    for (int i = 0; i < 4; ++i) q[i] = now[i];
  }
}

}  // namespace detail

// ---- private state ------------------------------------------------------------------------

struct World::Impl {
  struct Geom {
    dGeomID id = nullptr;
    int body = -1;
    MaterialId material;
    double reach = 0.0;  // farthest point of the geom from its body's origin [m]
  };
  struct Wheel {
    int body = -1;
    Vec3 axle = Vec3::UnitY();
    double ring_radius = 0.0;
    double tube_radius = 0.0;
    MaterialId material;
  };
  struct Joint {
    dJointID id = nullptr;
    bool hinge = true;
    int body_a = -1;
    int body_b = -1;  // -1: the world
    // A hinge's motor is a separate one-axis angular motor between the same bodies: then
    // the hinge's 5 rows stay purely unbounded, which ODE's LCP factorises in one block,
    // and only the motor row is a bounded LCP row.
    dJointID motor = nullptr;
    dJointFeedback motor_feedback{};
  };
  // Who a contact of the current step belongs to.
  struct ContactOwner {
    int wheel = -1;
    int body = -1;
  };

  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dGeomID ground = nullptr;
  dJointGroupID contact_group = nullptr;
  dThreadingImplementationID threading = nullptr;

  std::vector<dBodyID> bodies;
  std::vector<Geom> geoms;
  std::vector<Wheel> wheels;
  std::vector<std::unique_ptr<Joint>> joints;  // stable addresses for the feedback

  std::vector<std::string> material_names;
  std::vector<ContactMaterial> materials;  // n x n, symmetric
  double friction_scale = 1.0;

  // outputs of the last step
  std::vector<double> wheel_normal_force;
  std::vector<char> touched_ground;
  std::array<dJointFeedback, kMaxContacts> contact_feedback{};
  std::array<ContactOwner, kMaxContacts> contact_owner{};
  int num_contacts = 0;

  const ContactMaterial& pair(MaterialId a, MaterialId b) const {
    const std::size_t n = material_names.size();
    return materials[static_cast<std::size_t>(a.index) * n + static_cast<std::size_t>(b.index)];
  }
};

}  // namespace engine
