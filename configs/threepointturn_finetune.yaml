# ThreePointTurn's second stage: fine-tuning the first run's networks (umv train --init-from)
# with configs/threepointturn.yaml's task, no entropy bonus and lr 1e-4. The first run sat
# at the curriculum's first level at 60-75% success with its action std at 1.2; without the
# bonus the std can shrink, as it did for DriftTurn's second stage (0.5 to 0.15).
base: threepointturn.yaml
ppo:
  learning_rate: 0.0001
  entropy_coef: 0.0
