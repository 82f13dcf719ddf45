# Backflip, sixth stage (in place of the fifth): configs/backflip_stage4.yaml fine-tuned from
# the fourth stage's committed networks (policies/unfinished/backflip, level 0.975: 47.9% in
# umv eval --level 0.975, 0% at level 1) in two quarter-size steps to level 1: the assist
# 5 N m, 2.5 N m and none, the margin 0.375, 0.3375 and 0.3 m, promoting at 40%. At level 1
# the fourth stage misses the run-up's waypoints 3-5 (93 of 99 attempts): the recorded
# attempts drift 0.3 m sideways after a trigger while turning, inside the 0.375 m margin of
# level 0.975 but not the 0.3 m of level 1; the fifth stage's file margin at 0.975 took the
# flip away (2.9%). Training success under exploration noise runs below umv eval's (35-50%
# vs 47.9% at 0.975), hence 40%.
base: backflip_stage4.yaml
task:
  curriculum:
    height_start: 0.975                  # [-]
    height_step: 0.0125                  # [-]
    assist_torque_start: 5               # [N m]
    margin_start: 1.25                   # [-]
    threshold_start: 1.25                # [-]
    promote_at: 0.4                      # [-]
