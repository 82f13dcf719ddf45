// Parameters of the UMV: geometry, masses, actuators, tyre contact and simulation. The
// defaults below are compiled in; umv_model/params/umv.yaml ships the same values with
// their units. Every field is listed once in ParamFields(), which drives loading, saving
// and validation.
#pragma once

#include <string>

#include "common/fields.h"
#include "engine/world.h"

namespace umv {

/// Geometry of the bicycle and the boing, in the model frame: x forward, z up, origin on
/// the ground midway between the two wheel contacts.
struct GeometryParams {
  double wheel_radius = 0.20;          ///< outer tyre radius, rolling radius [m]
  double tyre_tube_radius = 0.025;     ///< torus tube radius of the tyre's cross-section [m]
  double wheel_width = 0.05;           ///< for the wheel's inertia only [m]
  double wheelbase = 0.80;             ///< axle to axle [m]
  double steering_rake_deg = 20.0;     ///< steering axis tilt back from vertical [deg]
  double trail = 0.073;                ///< front contact to steering-axis ground point [m]
  double head_height = 0.55;           ///< top of the fork, on the steering axis [m]
  double frame_height = 0.40;          ///< height of the frame box's centre [m]
  double frame_width = 0.06;           ///< [m]
  double frame_thickness = 0.10;       ///< [m]
  double boing_pivot_x = -0.05;        ///< lower-body joint, ahead of the midpoint [m]
  double boing_pivot_height = 0.55;    ///< lower-body joint height [m]
  double lower_link_length = 0.30;     ///< lower-body joint to upper-body joint [m]
  double upper_link_com_offset = 0.30; ///< upper-body joint to the upper link's COM [m]
  double boing_fold_angle_deg = 15.0;  ///< both links' angle to the horizontal at q = 0 [deg]
  double upper_box_length = 0.20;      ///< the upper link's battery box, along the link [m]
  double upper_box_width = 0.30;       ///< [m]
  double upper_box_height = 0.12;      ///< [m]
};

/// Masses; the boing (both links) carries most of the 26 kg.
struct MassParams {
  double frame = 4.0;        ///< [kg]
  double fork = 1.0;         ///< [kg]
  double front_wheel = 1.5;  ///< [kg]
  double rear_wheel = 1.5;   ///< [kg]
  double boing_lower = 6.0;  ///< lower link [kg]
  double boing_upper = 12.0; ///< upper link with the batteries [kg]
};

/// A position-controlled joint: PD law tau = kp (q_des - q) + kd (qd_des - qd), clipped
/// to the torque limit, with the PD's implied velocity target clipped to the speed limit.
struct PositionActuatorParams {
  double kp = 800.0;           ///< [N m / rad]
  double kd = 40.0;            ///< [N m s / rad]
  double torque_limit = 150.0; ///< [N m]
  double speed_limit = 20.0;   ///< [rad/s]
  double lower_limit = 0.0;    ///< joint stop [rad]
  double upper_limit = 1.0;    ///< joint stop [rad]
  double nominal = 0.5;        ///< position at reset and the default target [rad]
};

/// The rear wheel's velocity servo: tau = kd (qd_des - qd), clipped.
struct WheelActuatorParams {
  double kd = 10.0;           ///< [N m s / rad]
  double torque_limit = 20.0; ///< [N m]
  double speed_limit = 25.0;  ///< [rad/s]
};

struct ActuatorParams {
  PositionActuatorParams upper_body{1500.0, 80.0, 150.0, 20.0, 0.0, 2.5, 1.0};
  PositionActuatorParams lower_body{1500.0, 80.0, 200.0, 20.0, 0.0, 1.25, 0.5};
  PositionActuatorParams fork{60.0, 3.0, 15.0, 8.0, -0.7, 0.7, 0.0};
  WheelActuatorParams rear_wheel;
};

/// Contact materials; tyres use a friction pyramid with separate longitudinal and lateral
/// coefficients. Body geoms (frame, fork, boing) touching the ground mean a fall.
struct ContactParams {
  engine::ContactMaterial front_tyre{1.0, 1.0, 1.0e5, 1.0e3, 0.0, 0.0};
  engine::ContactMaterial rear_tyre{1.0, 1.0, 1.0e5, 1.0e3, 0.0, 0.0};
  engine::ContactMaterial body{0.6, 0.6, 1.0e5, 1.0e3, 0.0, 0.0};
  double surface_layer = 0.001;      ///< allowed penetration before correction [m]
  double max_correcting_vel = 1.0;   ///< cap on penetration-correction speed [m/s]
};

struct SimParams {
  double dt = 0.005;                ///< physics step [s]
  int decimation = 4;               ///< physics steps per policy step [-]
  int action_delay_steps = 0;       ///< policy steps between action and effect, 0 or 1 [-]
  double max_linear_speed = 50.0;   ///< blow-up threshold [m/s]
  double max_angular_speed = 300.0; ///< blow-up threshold [rad/s]
};

/// Everything that defines a UMV. Immutable once built (Model/Data split).
struct UmvParams {
  GeometryParams geometry;
  MassParams mass;
  ActuatorParams actuators;
  ContactParams contact;
  SimParams sim;
  double TotalMass() const;
};

/// A bad parameter file or value. what() names the file, the key and the fix.
using ParamError = common::ConfigError;

/// Every parameter of `p`, in file order, bound to its member.
common::Fields ParamFields(UmvParams& p);

/// Reads a parameter file. Keys not in the file keep their defaults. Throws ParamError
/// naming the file and key for unknown keys, wrong types and out-of-range values.
UmvParams LoadParams(const std::string& path);
/// LoadParams(path), or the compiled-in defaults when `path` is empty.
UmvParams LoadParamsOrDefaults(const std::string& path);
/// Parses YAML text; `origin` names it in errors.
UmvParams ParseParams(const std::string& yaml_text, const std::string& origin);
/// Writes every parameter with its unit as a comment; atomic (temp file, then rename).
void SaveParams(const UmvParams& p, const std::string& path);
/// The YAML text SaveParams writes.
std::string FormatParams(const UmvParams& p);
/// Checks ranges and relations between fields; throws ParamError naming `origin`.
void ValidateParams(const UmvParams& p, const std::string& origin);

}  // namespace umv
