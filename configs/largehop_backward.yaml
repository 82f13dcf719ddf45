# LargeHop that really backs up and stands: its second stage (configs/largehop_finetune.yaml,
# from the first run's checkpoint policies/largehop/stage1) with the speed kernel narrowed
# from 1 to 0.4 m/s (rewards.speed_tracking_sigma, ours), as configs/minihop_backward.yaml
# does for MiniHop. The shipped LargeHop rolls forward on the driving test's track-stand and
# backward legs.
base: largehop_finetune.yaml
task:
  rewards:
    speed_tracking_sigma: 0.4            # [m/s]
