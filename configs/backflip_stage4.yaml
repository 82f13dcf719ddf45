# Backflip, fourth stage (in place of the second, beside the third): configs/backflip_stage3.yaml
# fine-tuned from the third stage's networks after 18.4M steps (runs/bf3), from its level
# 0.95 (assist 10 N m; 5 N m at 0.975, none at 1), with the action std floor at 0.1 instead
# of 0.3. At level 0.95 the third stage finished 41% of its training stunts, while umv eval
# --level 0.95 (the mean action) gave 60.6%: the exploration noise held the curriculum back.
base: backflip_stage3.yaml
task:
  curriculum:
    height_start: 0.95                   # [-]
    assist_torque_start: 10              # [N m]
ppo:
  min_noise_std: 0.1                     # [-]
