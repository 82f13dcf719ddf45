# configs/threepointturn_polish.yaml continued from that run's networks (umv train
# --init-from runs/tpt_pol at 62M steps, 81.9% of the full stunt in umv eval) with the action
# std allowed down to 0.1: the polish run sat at the 0.2 floor for all its 62M steps, and its
# noisy rollouts finished 52-55% of the turns that the mean action finishes 82% of.
base: threepointturn_polish.yaml
ppo:
  min_noise_std: 0.1                     # [-] action standard deviation lower bound
