# DriftTurn's last stage: configs/driftturn_heading.yaml fine-tuned from that run's networks
# (umv train --init-from) with a fixed, small learning rate and twice the environments. The
# heading run's policy, saved every 50 iterations, succeeds in 74-81% of the stunts of 300-500
# evaluation episodes from one checkpoint to the next; smaller, less noisy steps should
# settle it.
base: driftturn_heading.yaml
ppo:
  learning_rate: 0.00002                 # [-] initial learning rate
  schedule: "fixed"                      # [-] adaptive (from the KL) or fixed
runner:
  num_envs: 1024                         # [-] parallel environments
