// engine::World: contacts, stepping, snapshots.
#include "engine/world.h"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "world_impl.h"

namespace engine {

using detail::EnsureThreadData;
using detail::Finite3;
using detail::SetCanonicalQuaternion;
using detail::SetExactQuaternion;

// ---- stepping -----------------------------------------------------------------------------

void World::Collide() {
  auto& m = *impl_;
  m.num_contacts = 0;
  const double h = config_.dt;
  const MaterialId ground = kGroundMaterial;

  auto add_contact = [&](const dContactGeom& geom, const ContactMaterial& mat,
                         const Vec3* fdir1, int wheel, int body) {
    if (m.num_contacts >= kMaxContacts) {
      ++health_.contacts_dropped;
      return;
    }
    dContact c{};
    c.geom = geom;
    c.surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
    c.surface.mu = mat.mu_longitudinal * m.friction_scale;
    if (fdir1 != nullptr) {
      c.surface.mode |= dContactMu2 | dContactFDir1;
      c.surface.mu2 = mat.mu_lateral * m.friction_scale;
      c.fdir1[0] = fdir1->x();
      c.fdir1[1] = fdir1->y();
      c.fdir1[2] = fdir1->z();
      if (mat.lateral_slip > 0) {
        c.surface.mode |= dContactSlip2;
        c.surface.slip2 = mat.lateral_slip;
      }
    }
    if (mat.restitution > 0) {
      c.surface.mode |= dContactBounce;
      c.surface.bounce = mat.restitution;
      c.surface.bounce_vel = 0.1;
    }
    // spring-damper to ERP/CFM (ODE manual): erp = h k / (h k + c), cfm = 1 / (h k + c)
    const double denom = h * mat.stiffness + mat.damping;
    c.surface.soft_erp = h * mat.stiffness / denom;
    c.surface.soft_cfm = 1.0 / denom;
    dJointID j = dJointCreateContact(m.world, m.contact_group, &c);
    dJointAttach(j, m.bodies[static_cast<std::size_t>(body)], nullptr);
    const auto k = static_cast<std::size_t>(m.num_contacts);
    dJointSetFeedback(j, &m.contact_feedback[k]);
    m.contact_owner[k] = {wheel, body};
    ++m.num_contacts;
  };

  // tyres: one analytic contact each at the torus' lowest point
  for (std::size_t w = 0; w < m.wheels.size(); ++w) {
    const WheelGroundState s = wheel_ground_state(WheelId{static_cast<int>(w)});
    if (!s.in_contact) continue;
    dContactGeom geom{};
    geom.pos[0] = s.point.x();
    geom.pos[1] = s.point.y();
    geom.pos[2] = s.point.z();
    geom.normal[2] = 1.0;
    geom.depth = s.penetration;
    const bool has_dir = s.rolling_direction.squaredNorm() > 0.5;  // skipped when lying flat
    add_contact(geom, m.pair(m.wheels[w].material, ground), has_dir ? &s.rolling_direction : nullptr,
                static_cast<int>(w), m.wheels[w].body);
  }

  // other geoms against the ground plane
  std::array<dContactGeom, 8> found{};
  const double reject_above = config_.ground_height + config_.contact_surface_layer;
  for (const auto& g : m.geoms) {
    // a geom whose every point is above the ground cannot touch it
    if (dBodyGetPosition(m.bodies[static_cast<std::size_t>(g.body)])[2] - g.reach > reject_above)
      continue;
    const int n = dCollide(g.id, m.ground, static_cast<int>(found.size()), found.data(),
                           sizeof(dContactGeom));
    for (int i = 0; i < n; ++i)
      add_contact(found[static_cast<std::size_t>(i)], m.pair(g.material, ground), nullptr, -1,
                  g.body);
  }
}

bool World::StateIsHealthy() const {
  const double v2 = config_.max_linear_speed * config_.max_linear_speed;
  const double w2 = config_.max_angular_speed * config_.max_angular_speed;
  for (dBodyID b : impl_->bodies) {
    const dReal* p = dBodyGetPosition(b);
    const dReal* q = dBodyGetQuaternion(b);
    const dReal* v = dBodyGetLinearVel(b);
    const dReal* w = dBodyGetAngularVel(b);
    if (!Finite3(p) || !Finite3(v) || !Finite3(w) || !Finite3(q) || !std::isfinite(q[3]))
      return false;
    if (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > v2) return false;
    if (w[0] * w[0] + w[1] * w[1] + w[2] * w[2] > w2) return false;
  }
  return true;
}

StepStatus World::Step() {
  EnsureThreadData();
  auto& m = *impl_;
  Collide();
  if (config_.step_method == StepMethod::kDirect)
    dWorldStep(m.world, config_.dt);
  else
    dWorldQuickStep(m.world, config_.dt);

  // read this step's contact forces before the contacts go
  std::fill(m.wheel_normal_force.begin(), m.wheel_normal_force.end(), 0.0);
  std::fill(m.touched_ground.begin(), m.touched_ground.end(), 0);
  for (int k = 0; k < m.num_contacts; ++k) {
    const auto& owner = m.contact_owner[static_cast<std::size_t>(k)];
    if (owner.wheel >= 0)
      m.wheel_normal_force[static_cast<std::size_t>(owner.wheel)] +=
          m.contact_feedback[static_cast<std::size_t>(k)].f1[2];
    else
      m.touched_ground[static_cast<std::size_t>(owner.body)] = 1;
  }
  dJointGroupEmpty(m.contact_group);
  // keep every quaternion at a fixed point of ODE's normalisation, so that a snapshot
  // restores to exactly the live state and taking one changes nothing
  for (dBodyID b : m.bodies) SetCanonicalQuaternion(b, dBodyGetQuaternion(b));
  time_ += config_.dt;
  ++steps_;
  if (!StateIsHealthy()) {
    ++health_.blow_ups;
    return StepStatus::kBlowUp;
  }
  return StepStatus::kOk;
}

WorldState World::Snapshot() const {
  WorldState s;
  s.time = time_;
  s.steps = steps_;
  s.bodies.resize(impl_->bodies.size());
  for (std::size_t i = 0; i < impl_->bodies.size(); ++i) {
    dBodyID b = impl_->bodies[i];
    BodyState& out = s.bodies[i];
    const dReal* p = dBodyGetPosition(b);
    const dReal* q = dBodyGetQuaternion(b);
    const dReal* v = dBodyGetLinearVel(b);
    const dReal* w = dBodyGetAngularVel(b);
    for (int k = 0; k < 3; ++k) {
      out.position[static_cast<std::size_t>(k)] = p[k];
      out.linear_velocity[static_cast<std::size_t>(k)] = v[k];
      out.angular_velocity[static_cast<std::size_t>(k)] = w[k];
    }
    for (int k = 0; k < 4; ++k) out.quaternion[static_cast<std::size_t>(k)] = q[k];
  }
  return s;
}

void World::Restore(const WorldState& state) { SetState(state, true); }
void World::Place(const WorldState& state) { SetState(state, false); }

void World::SetState(const WorldState& state, bool exact) {
  auto& m = *impl_;
  ThrowUnless(state.bodies.size() == m.bodies.size(),
              "World::Restore: the state has " + std::to_string(state.bodies.size()) +
                  " bodies, world has " + std::to_string(m.bodies.size()));
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    dBodyID b = m.bodies[i];
    const BodyState& in = state.bodies[i];
    dBodySetPosition(b, in.position[0], in.position[1], in.position[2]);
    if (exact)
      SetExactQuaternion(b, in.quaternion.data());
    else
      SetCanonicalQuaternion(b, in.quaternion.data());
    dBodySetLinearVel(b, in.linear_velocity[0], in.linear_velocity[1], in.linear_velocity[2]);
    dBodySetAngularVel(b, in.angular_velocity[0], in.angular_velocity[1],
                       in.angular_velocity[2]);
    dBodySetForce(b, 0, 0, 0);
    dBodySetTorque(b, 0, 0, 0);
  }
  std::fill(m.wheel_normal_force.begin(), m.wheel_normal_force.end(), 0.0);
  std::fill(m.touched_ground.begin(), m.touched_ground.end(), 0);
  time_ = state.time;
  steps_ = state.steps;
}

}  // namespace engine
