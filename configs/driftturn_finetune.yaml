# DriftTurn's second stage (policies/driftturn): fine-tuning the first run's networks with
# umv train --init-from, from the curriculum level where the first run had stalled (0.9,
# 60-75% success): configs/driftturn.yaml's task (the slippery floor) except that the
# curriculum starts at level 0.9 with that level's margin and yaw-key factors, and no
# entropy bonus, lr 1e-4 and 512 environments, as for LargeHop's second stage.
task:
  randomization:
    friction: {enabled: true, min: 0.3, max: 0.6}  # [-] friction coefficient scale
  curriculum:
    height_start: 0.9                    # [-] the first run's last level
    margin_start: 1.1667                 # [-] configs/driftturn.yaml's factor at level 0.9
    threshold_start: 1.4167              # [-] configs/driftturn.yaml's factor at level 0.9
ppo:
  learning_rate: 0.0001
  entropy_coef: 0.0
runner:
  num_envs: 512
