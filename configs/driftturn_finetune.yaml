# DriftTurn's second stage: fine-tuning the first run's networks (umv train --init-from) on
# configs/driftturn.yaml's slippery floor, from that run's last curriculum level, with no
# entropy bonus, lr 1e-4 and twice the samples per iteration.
base: driftturn.yaml
task:
  curriculum:
    height_start: 0.9                    # [-] the first run's last level
    margin_start: 1.1667                 # [-] configs/driftturn.yaml's factor at level 0.9
    threshold_start: 1.4167              # [-] configs/driftturn.yaml's factor at level 0.9
ppo:
  learning_rate: 0.0001
  entropy_coef: 0.0
runner:
  num_envs: 512
