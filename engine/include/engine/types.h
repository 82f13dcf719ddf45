// Basic types of the engine: vectors, strong handles, and the precondition helper.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <sstream>
#include <stdexcept>
#include <string>

namespace engine {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;  // Eigen stores (x, y, z, w); ODE uses (w, x, y, z).

/// Strong index of a rigid body inside one World.
struct BodyId {
  int index = -1;
  bool valid() const { return index >= 0; }
  friend bool operator==(BodyId, BodyId) = default;
};

/// Strong index of a joint inside one World.
struct JointId {
  int index = -1;
  bool valid() const { return index >= 0; }
  friend bool operator==(JointId, JointId) = default;
};

/// Strong index of a collision geom (box, sphere, cylinder) inside one World.
struct GeomId {
  int index = -1;
  bool valid() const { return index >= 0; }
};

/// Strong index of a wheel (analytic torus tyre) inside one World.
struct WheelId {
  int index = -1;
  bool valid() const { return index >= 0; }
};

/// Strong index of a contact material; 0 is the default material.
struct MaterialId {
  int index = 0;
  friend bool operator==(MaterialId, MaterialId) = default;
};

/// The world frame, usable wherever a body is expected for a joint's second attachment.
inline constexpr BodyId kWorldBody{-1};

/// Throws std::invalid_argument with `message` when `condition` is false. On hot paths
/// pass a string literal (no allocation unless it throws), or test first and build the
/// message only on failure.
inline void ThrowUnless(bool condition, const char* message) {
  if (!condition) [[unlikely]] throw std::invalid_argument(message);
}
inline void ThrowUnless(bool condition, const std::string& message) {
  if (!condition) [[unlikely]] throw std::invalid_argument(message);
}

}  // namespace engine
