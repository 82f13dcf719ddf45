# Backflip, third stage (beside the second, on the other core): configs/backflip_stage2.yaml
# fine-tuned from the second stage's networks after 8.6M steps (runs/bf2), in half-size
# steps from its level 0.9: the assist 20 N m there, 15, 10, 5 and none at levels 0.925,
# 0.95, 0.975 and 1. The second stage went from 64% at level 0.9 (20 N m) to 5-10% at 0.95
# (10 N m).
base: backflip_stage2.yaml
task:
  curriculum:
    height_start: 0.9                    # [-]
    height_step: 0.025                   # [-]
    assist_torque_start: 20              # [N m]
