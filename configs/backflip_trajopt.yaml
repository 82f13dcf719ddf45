# Settings of `umv guideline trajopt` (trajopt/include/trajopt/backflip.h), the Backflip's
# guideline by trajectory optimization of the two-mass model. Keys left out keep the
# built-in values; the model's masses, centre-of-mass height, inertia, wheelbase, joint
# length range and its limits on the ground (model.tau_max, the couple of the wheels'
# normal forces, within the lower-body joint's torque limit: 200 N m; model.rw_max, the
# traction, within the rear motor's torque over the wheel radius: 100 N) come from the UMV
# parameters (umv_model/params/umv.yaml, or --params) unless set here under `model:`.
# With those limits the flip is at the edge (2026-12-18): hdd_max 40 or 30 finds no solution
# in the 0.8 s ground phase (Restoration_Failed or Maximum_Iterations_Exceeded), while with
# t_contact_max 2 it does with 30 m/s^2 by swinging the boing forward and back first.
speed: 1.5                 # [m/s] forward speed at the start
rotation_deg: 360          # [deg] backward rotation at landing
min_advance: 0.3           # [m] the bike lands at least this far ahead of the start
t_contact_min: 0.2         # [s] ground phase: crouch and push off
t_contact_max: 0.8
t_flight_min: 0.2          # [s] flight
t_flight_max: 1.2
contact_intervals: 25      # [-] collocation intervals (trapezoidal) per phase
flight_intervals: 40
w_hdd: 0.01                # [-] effort weights: joint acceleration, pitch torque, traction
w_tau: 0.001
w_rw: 0.001
model:
  hd_max: 4                # [m/s] boing extension speed limit
  hdd_max: 60              # [m/s^2] boing extension acceleration limit
  friction: 1              # [-] tyre friction, |r_w| <= friction f_z
run_out: 0.4               # [m] the guideline goes straight on this far after landing
