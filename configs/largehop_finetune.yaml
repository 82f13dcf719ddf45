# LargeHop's second stage (policies/largehop): fine-tuning the first run's networks with
# umv train --init-from. configs/train.yaml's defaults (keys left out keep them) except:
ppo:
  learning_rate: 0.0001               # the first run had adapted to about 1e-4
  entropy_coef: 0.0                   # its action std had crept from 0.44 to 0.60 over the last 20M steps
runner:
  num_envs: 512                       # twice the samples per iteration
task:
  curriculum:
    height_start: 1                   # the first run finished its curriculum
