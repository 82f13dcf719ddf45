# ThreePointTurn as a K-turn, third stage: configs/threepointturn_k2.yaml from the third
# backing-up stage (runs/tpt_bw3, configs/threepointturn_backward3.yaml: the speed term 5
# per second with a 0.25 m/s kernel, mean speed -0.33 m/s on the driving test's -0.8 m/s
# leg), with that term between the stunts as well.
base: threepointturn_k2.yaml
task:
  rewards:
    speed_tracking: 5                    # [1/s]
    speed_tracking_sigma: 0.25           # [m/s]
