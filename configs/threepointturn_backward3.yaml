# Backing up, third stage: configs/threepointturn_backward2.yaml fine-tuned from its second
# stage (runs/tpt_bw2, 19.7M steps) with the speed term weighted 5 instead of 3 and its kernel
# narrowed further to 0.25 m/s. The second stage stands still on the driving test's
# track-stands (mean speed 0.09 m/s) and backs up, slowly: -0.17 m/s on the -0.8 m/s leg,
# -0.24 m/s on the -0.5 m/s turning one (falls in 3 of 10 tests); its training return had
# stopped growing after about 4M steps.
base: threepointturn_backward2.yaml
task:
  rewards:
    speed_tracking: 5                    # [1/s]
    speed_tracking_sigma: 0.25           # [m/s]
