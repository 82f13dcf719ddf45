# MiniHop from the ThreePointTurn's second driving-only backing-up stage (runs/tpt_bw2,
# configs/threepointturn_backward2.yaml: it stands, and backs up at -0.17 m/s on the driving
# test's -0.8 m/s leg) with configs/minihop_backward.yaml's 0.4 m/s speed kernel and
# MiniHop's own commands (-1 to 2 m/s). configs/minihop_backward.yaml from scratch learned
# the hop but not the speed commands: it rides at 0.8-1.1 m/s on every leg, backing-up and
# track-stand included. The heading observation is that stage's (its networks' inputs).
base: minihop_backward.yaml
task:
  observations:
    heading: true                        # [-]
