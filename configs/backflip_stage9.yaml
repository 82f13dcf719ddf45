# Backflip, ninth stage: configs/backflip_stage7.yaml from its committed networks
# (policies/unfinished/backflip/stage7: 3.0% at level 1) with the assist only in flight
# (curriculum.assist_in_flight_only, ours) and larger at the start: 20, 15, 10, 5 and 0 N m
# at levels 0.95, 0.9625, 0.975, 0.9875 and 1 (margin and key thresholds widened by up to
# 1.25 as in stage 7). Evaluating that policy at level 0.975
# (30 episodes) with the assist of its training everywhere in the sequence gives 47%, the
# same torque in flight only 51%, 10 N m in flight 74% and 20 N m 94%: the push-off does
# not lean on the assist, the flight lacks rotation.
base: backflip_stage7.yaml
task:
  curriculum:
    height_start: 0.95                   # [-]
    height_step: 0.0125                  # [-]
    assist_torque_start: 20              # [N m]
    assist_in_flight_only: true          # [-]
#
# Result (2026-12-17, tenth session; runs/bf9, not committed): from stage 7's networks it
# passed 0.95, 0.9625 and 0.975 on its first evaluations (89% and 84%), evaluated 24-57% at
# 0.9875 (5 N m in flight) and was promoted to level 1 after 9.8M steps; there its training
# success fell to 0% within 4M steps (stopped at 17.5M). umv eval --episodes 100 at level 1:
# 1 of 100 just after the promotion, 0 of 100 at the stop (the failures turn 264 degrees).
# With the lower-body joint's torque limit at 200 N m (2026-12-18, eleventh session; then a
# parameter file, now the UMV's own limit; policies/unfinished/backflip/lower_body_200): level
# 1 after about 2.5M steps, training success there 19% rising to 57-63% after 202M steps;
# umv eval at level 1 with that file 61.4% (113 of 184). At 175 N m: 9.5% after 9.4M steps.
