# ThreePointTurn's fourth stage: fine-tuning the third stage's networks (umv train
# --init-from) with its task (the margin at 0.3 m throughout) and no entropy bonus. In the
# third stage the bonus drove the action std from 0.26 to 1.17 in 21M steps with no success
# in training, while the mean action had learned to stop, back up and start the third leg
# (recorded attempts) and fell in 31 of 50 attempts; the std is capped at 0.8 here so that
# the training rollouts come closer to what the mean action does.
base: threepointturn_tight.yaml
ppo:
  entropy_coef: 0.0
  init_noise_std: 0.8                   # [-] (the std comes from the third stage)
  max_noise_std: 0.8
