# MiniHop that really backs up and stands: configs/train.yaml's defaults (those of the
# shipped policies/minihop) with the speed kernel narrowed from 1 to 0.4 m/s
# (rewards.speed_tracking_sigma, ours), trained from scratch. With the paper's kernel
# exp(-dv^2), standing still when told to back up at 0.8 m/s still earns 53% of the speed
# term, and the shipped policy rolls forward at 0.9-1.0 m/s on every leg of the driving
# test; with 0.4 m/s it earns 2%. The ThreePointTurn's driving-only stage with this kernel
# learned to back up (configs/threepointturn_backward2.yaml).
task:
  rewards:
    speed_tracking_sigma: 0.4            # [m/s]
