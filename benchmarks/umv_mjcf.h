// An MJCF (MuJoCo XML) model of the same UMV, generated from a built UmvSim, so that the
// physics benchmarks can time ODE and MuJoCo on equivalent robots.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <string>

#include "umv_model/umv.h"

namespace umv_bench {

/// Name of the frame's free joint in the generated model.
inline constexpr const char* kMjcfRootJoint = "root";
/// Names of the generated hinges: the actuated ones in umv::Actuator order, then the
/// passive front wheel. The model's actuators follow umv::Actuator order too, so
/// `ctrl[i] = action[i]`.
inline constexpr std::array<const char*, 5> kMjcfHinges = {"upper_body", "lower_body", "fork",
                                                           "rear_wheel", "front_wheel"};
/// Index of the passive front-wheel hinge in kMjcfHinges.
inline constexpr int kMjcfFrontWheelHinge = 4;

/// Collision shape of the tyres in the generated model; both give one contact per wheel on
/// flat ground, like the engine's analytic torus contact, and cost about the same.
enum class MjcfTyre {
  /// Sphere of the tyre's outer radius: the bike leans about the wheel centres, so it
  /// falls more slowly than the torus model and a fallen bike rests on its wheels.
  kSphere,
  /// Ellipsoid with semi-axes (R, sqrt(r R), R), R the tyre radius and r its tube radius:
  /// matches the torus's contact height under lean to second order in the lean angle.
  kEllipsoid,
};

/// MJCF of the UMV in `sim`'s current pose (call it right after construction or a Reset):
/// every body's pose, mass and inertia and every hinge's anchor, axis and angle are read
/// from sim.world(). The hinges' `ref` is their current angle, so MuJoCo's qpos of a hinge
/// equals UmvSim's joint angle, and limits and position targets carry over unchanged.
/// Euler integrator, Newton solver, pyramidal cone, timestep params().sim.dt.
std::string UmvToMjcf(const umv::UmvSim& sim, MjcfTyre tyre = MjcfTyre::kSphere);

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

/// Compiles MJCF text through an in-memory virtual file system; throws std::runtime_error
/// with MuJoCo's message when it does not compile.
MjModelPtr LoadMjcfString(const std::string& xml);

}  // namespace umv_bench
