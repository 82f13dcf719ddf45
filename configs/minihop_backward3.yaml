# MiniHop from the ThreePointTurn's third driving-only backing-up stage (runs/tpt_bw3,
# configs/threepointturn_backward3.yaml: -0.45 m/s on the driving test's -0.8 m/s leg)
# with its speed term (5 per second, a 0.25 m/s kernel) and MiniHop's own commands (-1 to
# 2 m/s), as configs/minihop_backward2.yaml does from the second stage.
base: minihop_backward2.yaml
task:
  rewards:
    speed_tracking: 5                    # [1/s]
    speed_tracking_sigma: 0.25           # [m/s]
