# Backing up, second stage: configs/threepointturn_backward.yaml fine-tuned from its first
# stage (runs/tpt_bw, 15M steps) with the speed kernel narrowed to 0.4 m/s
# (rewards.speed_tracking_sigma, ours). The first stage learned to stand (track-stand speed
# error 0.19 m/s in the driving test) but not to back up (0.83 m/s on the -0.8 m/s leg):
# with the paper's kernel, standing still when told to back up at 0.8 m/s earns
# exp(-0.64) = 53% of the term, backing up risks a fall. With 0.4 m/s it earns 1.8%.
base: threepointturn_backward.yaml
task:
  rewards:
    speed_tracking_sigma: 0.4            # [m/s]
