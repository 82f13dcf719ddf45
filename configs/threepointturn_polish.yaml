# ThreePointTurn's K-turn with its legs apart, polished, and driving at every commanded
# speed: the eighth attempt's networks (policies/unfinished/threepointturn_k_apart,
# configs/threepointturn_k9.yaml at curriculum level 1, 66.0% of the full stunt in umv eval)
# fine-tuned with umv train --init-from on the whole stunt from the start, with a fixed
# learning rate and four times the environments (the step that took LargeHop from 88.2% to
# 92.7% and DriftTurn from 74% to 89.8%), and with configs/train.yaml's speed commands up to
# 2 m/s between the stunts: the eighth attempt's commands stopped at 0.5 m/s, and 9 of its 10
# driving-test falls were on the 2 m/s leg. Result (policies/unfinished/threepointturn_polish,
# 103.2M steps): 81.2% of the full stunt and no fall in the 10 driving tests. Also stage 2 of
# the shipped policy (policies/threepointturn, from configs/threepointturn_scratch.yaml's
# run, on stunts/threepointturn_k_apart_tight.yaml): 96.9% after 22.1M steps.
base: threepointturn_k9.yaml
task:
  curriculum:
    height_start: 1                      # [-] the run being polished finished its curriculum
    length_start: 1                      # [-]
    threshold_start: 1                   # [-]
  commands:
    speed:
      max: 2                             # [m/s] forward speed command, upper end (train.yaml's)
ppo:
  learning_rate: 0.0001                  # [-] initial learning rate
  schedule: "fixed"                      # [-] adaptive (from the KL) or fixed
runner:
  num_envs: 1024                         # [-] parallel environments
