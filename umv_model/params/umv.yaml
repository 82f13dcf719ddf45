# UMV parameters. Units in the comments; keys left out keep their defaults.

geometry:
  wheel_radius: 0.2                      # [m] outer tyre radius (rolling radius)
  tyre_tube_radius: 0.025                # [m] torus tube radius of the tyre cross-section
  wheel_width: 0.05                      # [m] wheel width, for its inertia
  wheelbase: 0.8                         # [m] axle to axle
  steering_rake_deg: 20                  # [deg] steering axis tilt back from vertical
  trail: 0.073                           # [m] front contact to where the steering axis meets the ground
  head_height: 0.55                      # [m] top of the fork on the steering axis
  frame_height: 0.4                      # [m] height of the frame box centre
  frame_width: 0.06                      # [m] frame box width
  frame_thickness: 0.1                   # [m] frame box height
  boing_pivot_x: -0.05                   # [m] lower-body joint, ahead of the wheelbase midpoint
  boing_pivot_height: 0.55               # [m] lower-body joint height above ground
  lower_link_length: 0.3                 # [m] lower-body joint to upper-body joint
  upper_link_com_offset: 0.3             # [m] upper-body joint to the upper link's centre of mass
  boing_fold_angle_deg: 15               # [deg] both boing links' angle to the horizontal at joint angles 0
  upper_box_length: 0.2                  # [m] upper link battery box, along the link
  upper_box_width: 0.3                   # [m] upper link battery box, sideways
  upper_box_height: 0.12                 # [m] upper link battery box, across the link

mass:
  frame: 4                               # [kg] frame
  fork: 1                                # [kg] fork and handlebar
  front_wheel: 1.5                       # [kg] front wheel
  rear_wheel: 1.5                        # [kg] rear wheel
  boing_lower: 6                         # [kg] boing lower link
  boing_upper: 12                        # [kg] boing upper link with the batteries

actuators:
  upper_body:
    kp: 1500                             # [N m/rad] upper-body joint: PD stiffness
    kd: 80                               # [N m s/rad] upper-body joint: PD damping
    torque_limit: 150                    # [N m] upper-body joint: motor torque limit
    speed_limit: 20                      # [rad/s] upper-body joint: motor speed limit
    lower_limit: 0                       # [rad] upper-body joint: lower joint stop
    upper_limit: 2.5                     # [rad] upper-body joint: upper joint stop
    nominal: 1                           # [rad] upper-body joint: position at reset
  lower_body:
    kp: 1500                             # [N m/rad] lower-body joint: PD stiffness
    kd: 80                               # [N m s/rad] lower-body joint: PD damping
    torque_limit: 200                    # [N m] lower-body joint: motor torque limit
    speed_limit: 20                      # [rad/s] lower-body joint: motor speed limit
    lower_limit: 0                       # [rad] lower-body joint: lower joint stop
    upper_limit: 1.25                    # [rad] lower-body joint: upper joint stop
    nominal: 0.5                         # [rad] lower-body joint: position at reset
  fork:
    kp: 60                               # [N m/rad] fork (steering) joint: PD stiffness
    kd: 3                                # [N m s/rad] fork (steering) joint: PD damping
    torque_limit: 15                     # [N m] fork (steering) joint: motor torque limit
    speed_limit: 8                       # [rad/s] fork (steering) joint: motor speed limit
    lower_limit: -0.7                    # [rad] fork (steering) joint: lower joint stop
    upper_limit: 0.7                     # [rad] fork (steering) joint: upper joint stop
    nominal: 0                           # [rad] fork (steering) joint: position at reset
  rear_wheel:
    kd: 10                               # [N m s/rad] rear wheel velocity servo gain
    torque_limit: 20                     # [N m] rear wheel motor torque limit
    speed_limit: 25                      # [rad/s] rear wheel motor speed limit

contact:
  front_tyre:
    mu_longitudinal: 1                   # [-] front tyre on ground: Coulomb friction along the rolling direction
    mu_lateral: 1                        # [-] front tyre on ground: Coulomb friction sideways (low values let the wheel slide)
    stiffness: 1e+05                     # [N/m] front tyre on ground: normal contact stiffness (soft ERP)
    damping: 1000                        # [N s/m] front tyre on ground: normal contact damping (soft CFM)
    lateral_slip: 0                      # [m/s per N] front tyre on ground: force-dependent sideways slip, 0 = off
    restitution: 0                       # [-] front tyre on ground: bounce
  rear_tyre:
    mu_longitudinal: 1                   # [-] rear tyre on ground: Coulomb friction along the rolling direction
    mu_lateral: 1                        # [-] rear tyre on ground: Coulomb friction sideways (low values let the wheel slide)
    stiffness: 1e+05                     # [N/m] rear tyre on ground: normal contact stiffness (soft ERP)
    damping: 1000                        # [N s/m] rear tyre on ground: normal contact damping (soft CFM)
    lateral_slip: 0                      # [m/s per N] rear tyre on ground: force-dependent sideways slip, 0 = off
    restitution: 0                       # [-] rear tyre on ground: bounce
  body:
    mu_longitudinal: 0.6                 # [-] frame, fork or boing on ground: Coulomb friction along the rolling direction
    mu_lateral: 0.6                      # [-] frame, fork or boing on ground: Coulomb friction sideways (low values let the wheel slide)
    stiffness: 1e+05                     # [N/m] frame, fork or boing on ground: normal contact stiffness (soft ERP)
    damping: 1000                        # [N s/m] frame, fork or boing on ground: normal contact damping (soft CFM)
    lateral_slip: 0                      # [m/s per N] frame, fork or boing on ground: force-dependent sideways slip, 0 = off
    restitution: 0                       # [-] frame, fork or boing on ground: bounce
  surface_layer: 0.001                   # [m] penetration allowed before correction
  max_correcting_vel: 1                  # [m/s] cap on the penetration-correction speed

sim:
  dt: 0.005                              # [s] physics step
  decimation: 4                          # [-] physics steps per policy step
  action_delay_steps: 0                  # [-] policy steps between an action and its effect
  max_linear_speed: 50                   # [m/s] a body faster than this is a blow-up
  max_angular_speed: 300                 # [rad/s] a body spinning faster is a blow-up
