# LineRides-CPU training configuration (umv train). Units in the comments; keys left out keep their defaults.

task:
  method: "wasabi"                       # [-] lineride, or wasabi for the time-indexed baseline
  wasabi:
    interval_s: 0.06                     # [s] baseline: time between reference waypoints
    tracking: 10                         # [1/s] baseline: exp(-|x - r(t)|^2 / sigma^2)
    tracking_sigma: 0.15                 # [m] baseline: tracking reward width
    hold_s: 0.5                          # [s] baseline: the reference waits at its end this long
  episode:
    length_s: 20                         # [s] episode length
    switch_s:
      min: 3                             # [s] driving time before a stunt is triggered (t_switch), lower end
      max: 8                             # [s] driving time before a stunt is triggered (t_switch), upper end
    stunt_timeout_s: 8                   # [s] a stunt not finished by then fails
    initial_speed:
      min: 0                             # [m/s] forward speed at reset, lower end
      max: 1.5                           # [m/s] forward speed at reset, upper end
    start_at_command: true               # [-] the robot starts at its first speed command instead of initial_speed (ours)
    fall_roll: 1.2                       # [rad] |roll| beyond this in driving mode is a fall
    settle_s: 0                          # [s] a finished stunt counts once the robot has not fallen this long after it (ours)
    trigger_min_speed: 0.5               # [m/s] a stunt is triggered only while the speed command and the forward speed are at least this (ours; -10 = any time)
    trigger_max_yaw_rate: 0.3            # [rad/s] ... and while the yaw-rate command and the yaw rate are within +-this (ours; 10 = any)
    trigger_speed_tolerance: 0.3         # [m/s] ... and while the forward speed is within this of the speed command (ours; 10 = any)
    approach_speed:
      min: 0.8                           # [m/s] speed command (yaw rate 0) given when a stunt is due, until it starts (ours; 0 to 0 = none), lower end
      max: 1.5                           # [m/s] speed command (yaw rate 0) given when a stunt is due, until it starts (ours; 0 to 0 = none), upper end
    trigger_max_wait_s: 3                # [s] a due stunt starts after waiting this long for that gate, open or not (ours; 0 = it waits)
  commands:
    speed:
      min: -1                            # [m/s] forward speed command, lower end
      max: 2                             # [m/s] forward speed command, upper end
    speed_interval:
      min: 2                             # [s] speed command resampling interval, lower end
      max: 15                            # [s] speed command resampling interval, upper end
    yaw_rate:
      min: -1.5                          # [rad/s] yaw rate command, lower end
      max: 1.5                           # [rad/s] yaw rate command, upper end
    yaw_rate_interval:
      min: 3                             # [s] yaw rate command resampling interval, lower end
      max: 8                             # [s] yaw rate command resampling interval, upper end
    posture:
      min: 0.06                          # [rad] boing posture command (each joint), lower end
      max: 1                             # [rad] boing posture command (each joint), upper end
    posture_interval:
      min: 3                             # [s] posture command resampling interval, lower end
      max: 10                            # [s] posture command resampling interval, upper end
    standing_share: 0.15                 # [-] share of speed commands that ask for a track-stand (speed and yaw rate 0; ours)
    backward_share: 0                    # [-] share of the other speed commands that back up, from speed.min to 0 (ours; 0 = the whole range at once)
    backward_yaw_rate: 0                 # [rad/s] largest |yaw-rate command| while the speed command backs up (ours; 0 = the yaw_rate range)
  rewards:
    line: 10                             # [1/m] guideline tracking: -(change of distance to the goal)
    key_orientation: 5                   # [-] position-based key orientation: exp(-theta) on reaching its waypoint
    sequence_orientation: 1              # [1/rad] sequence-based key orientation: -(change of theta)
    stunt_success: 10                    # [-] once per finished stunt
    speed_tracking: 10                   # [1/s] exp(-|v - v_cmd|^2 / sigma^2)
    yaw_rate_tracking: 10                # [1/s] exp(-|w - w_cmd|^2 / sigma^2)
    posture_tracking: 3                  # [1/s] exp(-|rho - rho_cmd|^2 / sigma^2)
    action_smoothness: -1e-04            # [1/s] |a_t - a_(t-1)|^2
    fork_velocity: -0.001                # [s/rad^2] fork rate squared
    contact_force: -1e-06                # [1/(N^2 s)] max(F - threshold, 0)^2
    joint_limits: -1                     # [1/s] per joint outside its limits
    speed_limit: -3                      # [s/m^2] max(v - threshold, 0)^2
    termination: -20                     # [-] once on a failure termination
    fork_target_limit: 0                 # [1/(rad^2 s)] fork target beyond the fork's stops, squared excess
    speed_error: 0                       # [1/m] times |v - v_cmd| in driving mode: a pull toward the speed command at any distance (ours; 0 = off)
    yaw_rate_error: 0                    # [s/rad] times |w - w_cmd| in driving mode: a pull toward the yaw-rate command at any distance (ours; 0 = off)
    posture_error: 0                     # [1/(rad s)] times |rho - rho_cmd| in driving mode: a pull toward the posture command at any distance (ours; 0 = off)
    speed_tracking_sigma: 1              # [m/s] speed_tracking's sigma: 1 is the paper's kernel; lower pays less for standing when told to back up (ours)
    track_stand_speed_sigma: 0.5         # [m/s] speed_tracking's sigma while the command is a track-stand (speed and yaw rate 0); 0 = speed_tracking_sigma (ours)
    backward_speed_sigma: 0              # [m/s] speed_tracking's sigma while the speed command is backward (below 0); 0 = speed_tracking_sigma (ours)
    yaw_rate_tracking_sigma: 1           # [rad/s] yaw_rate_tracking's sigma: 1 is the paper's kernel (ours)
    track_stand_yaw_rate_sigma: 0        # [rad/s] yaw_rate_tracking's sigma while the command is a track-stand; 0 = yaw_rate_tracking_sigma (ours)
    posture_tracking_sigma: 1            # [rad] posture_tracking's sigma: 1 is the paper's kernel (ours)
    contact_force_threshold: 350         # [N] contact force penalty starts here
    speed_limit_threshold: 2             # [m/s] speed penalty starts here
    stunt_speed_limit_threshold: 100     # [m/s] in stunt mode the penalty starts at the lower threshold (ours)
  randomization:
    mass:
      enabled: true                      # [-] added mass ratio: randomize
      min: 0.9                           # [-] added mass ratio, lower end
      max: 1.1                           # [-] added mass ratio, upper end
    friction:
      enabled: true                      # [-] friction coefficient scale: randomize
      min: 0.7                           # [-] friction coefficient scale, lower end
      max: 1.5                           # [-] friction coefficient scale, upper end
    motor_strength:
      enabled: true                      # [-] motor strength ratio: randomize
      min: 0.85                          # [-] motor strength ratio, lower end
      max: 1.05                          # [-] motor strength ratio, upper end
    gains:
      enabled: true                      # [-] actuator gain scale: randomize
      min: 0.85                          # [-] actuator gain scale, lower end
      max: 1.15                          # [-] actuator gain scale, upper end
    action_delay: true                   # [-] action delay U{0, 1} steps
    action_delay_unit: "policy"          # [-] policy (0 or 20 ms) or physics (0 or 5 ms) steps
    observation_noise: true              # [-] add observation noise
    noise_free_share: 0.5                # [-] share of episodes without observation noise (ours; 0 = every episode has it)
    noise_joint_pos: 0.001               # [rad] joint position noise N(0, s)
    noise_joint_vel: 0.1                 # [rad/s] joint velocity noise N(0, s)
    noise_ang_vel: 0.1                   # [rad/s] angular velocity noise U[-s, s]
    noise_gravity: 0.015                 # [-] projected gravity noise U[-s, s]
    kicks: true                          # [-] push the base now and then
    kick_speed: 0.1                      # [m/s] push U[-s, s] per horizontal axis
    kick_interval:
      min: 5                             # [s] time between pushes, lower end
      max: 10                            # [s] time between pushes, upper end
  actions:
    clip: 3                              # [-] policy actions are clipped to +-clip
    scale_upper_body: 1                  # [rad] upper-body target = nominal + scale * a
    scale_lower_body: 0.5                # [rad] lower-body target = nominal + scale * a
    scale_fork: 0.5                      # [rad] fork target = scale * a
    scale_rear_wheel: 10                 # [rad/s] rear wheel rate target = scale * a
    command_feedforward: true            # [-] driving mode: targets start from the command (boing posture, rear wheel at the speed) instead of the nominal (ours)
  observations:
    heading: false                       # [-] actor also sees sin, cos of its heading in the trigger frame (ours)
  curriculum:
    height_start: 0.4                    # [-] guideline height scale at the start, 1 = no curriculum
    margin_start: 1                      # [-] margin factor at the start, back to 1 at the end
    threshold_start: 1                   # [-] key-orientation threshold factor at the start
    length_start: 1                      # [-] fraction of the waypoints kept at the start, all at the end
    assist_torque_start: 0               # [N m] nose-up torque on the base during a sequence at the start, none at the end (ours)
    assist_in_flight_only: false         # [-] the assist only while no wheel touches the ground (ours)
    height_step: 0.1                     # [-] height scale added at each promotion
    promote_at: 0.8                      # [-] success rate over a window that promotes
    demote_below: 0.3                    # [-] success rate over a window below which the level steps back (ours; 0 = never)
    height_min: 0                        # [-] lowest level a demotion reaches, below height_start if set (ours; 0 = height_start)
    window: 200                          # [-] triggered stunts per window
    eval_episodes: 0                     # [-] 0: promote on training success; N: on N evaluation episodes (the mean action, ours)
    eval_every: 50                       # [-] iterations between those evaluations

ppo:
  actor_hidden: [128, 128]               # [-] actor hidden layer sizes (ELU)
  critic_hidden: [128, 128]              # [-] critic hidden layer sizes (ELU)
  init_noise_std: 1                      # [-] initial action standard deviation
  max_noise_std: 1                       # [-] action standard deviation upper bound
  final_max_noise_std: 0.2               # [-] that bound at the run's last iteration, falling linearly from max_noise_std (ours; 0 = constant)
  min_noise_std: 0                       # [-] action standard deviation lower bound, 0 = none
  steps_per_env: 24                      # [-] rollout steps per environment and iteration
  epochs: 5                              # [-] passes over each rollout
  mini_batches: 4                        # [-] mini-batches per epoch
  clip: 0.2                              # [-] surrogate and value clipping
  gamma: 0.99                            # [-] discount
  lambda: 0.95                           # [-] GAE lambda
  value_coef: 1                          # [-] value loss weight
  entropy_coef: 0                        # [-] entropy bonus weight
  learning_rate: 0.001                   # [-] initial learning rate
  schedule: "adaptive"                   # [-] adaptive (from the KL) or fixed
  desired_kl: 0.01                       # [-] target KL of the adaptive schedule
  lr_factor: 1.5                         # [-] adaptive schedule step
  lr_min: 1e-05                          # [-] adaptive schedule lower bound
  lr_max: 0.01                           # [-] adaptive schedule upper bound
  max_grad_norm: 1                       # [-] gradient-norm clipping
  clipped_value_loss: true               # [-] clip the value loss
  normalize_advantages: true             # [-] normalize advantages per rollout
  advantages_by_mode: true               # [-] normalize the driving-mode and the stunt-mode advantages apart (ours)
  normalize_observations: true           # [-] empirical observation normalization
  symmetry_coef: 1                       # [-] symmetry loss weight: the mirrored driving observation gives the mirrored action (ours; 0 = off)

wasabi:
  style: 3                               # [1/s] baseline: style reward weight (normalized critic output)
  critic_hidden: [128, 128]              # [-] baseline: Wasserstein critic hidden layers (ELU)
  learning_rate: 5e-04                   # [-] baseline: critic learning rate
  gradient_penalty: 5                    # [-] baseline: gradient penalty weight on reference samples
  epochs: 4                              # [-] baseline: critic steps per iteration
  batch: 1024                            # [-] baseline: policy transitions per critic step, at most

runner:
  num_envs: 256                          # [-] parallel environments
  iterations: 3000                       # [-] iterations of the run
  threads: 1                             # [-] worker threads
  seed: 1                                # [-] random seed of the run
  checkpoint_every: 50                   # [-] iterations between checkpoints
  time_budget_s: 0                       # [s] stop after this wall time, 0 = none
  driving_only: false                    # [-] never trigger the stunt
  driving_iterations: 0                  # [-] first phase: iterations in which no environment triggers the stunt (ours)
  driving_share: 0.5                     # [-] share of the environments that never trigger the stunt (ours)
