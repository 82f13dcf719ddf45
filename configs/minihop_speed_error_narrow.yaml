# configs/minihop_speed_error.yaml with the speed kernel narrowed to 0.4 m/s as well
# (rewards.speed_tracking_sigma): the kernel pays for being close, the linear term pulls
# from afar.
base: minihop_speed_error.yaml
task:
  rewards:
    speed_tracking_sigma: 0.4            # [m/s]
