# Backflip, fifth stage (in place of the third, beside the fourth): configs/backflip_stage4.yaml
# fine-tuned from the fourth stage's networks after 16M steps (runs/bf4, level 0.975), with
# the file's margin and thresholds at every level. At level 0.975 the fourth stage gives
# 46.6% (umv eval --level 0.975, 60 episodes) and 5.0% with the assist switched off, but 0%
# at level 1, where 56 of 60 attempts miss waypoint 4 or 5 (the run-up, before the push-off):
# the margin the curriculum widened (0.375 m at 0.975) is 0.3 m there.
base: backflip_stage4.yaml
task:
  curriculum:
    height_start: 0.975                  # [-]
    assist_torque_start: 5               # [N m]
    margin_start: 1                      # [-]
    threshold_start: 1                   # [-]
