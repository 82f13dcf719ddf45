# configs/threepointturn_k6.yaml from its run's networks at its level 0.825 (20 of the 24
# waypoints) with the margin widened at the curriculum's start (1.5 x 0.3 m, back to the
# file's 0.3 m at level 1). That run passed 0.825 and then finished none at 0.85 for 12M
# steps: recorded, it rides the second arc 25-30 degrees behind the line's heading, reaches
# waypoint 20 inside the margin, and falls trying to turn onto waypoint 21.
base: threepointturn_k6.yaml
task:
  curriculum:
    height_start: 0.825                  # [-]
    length_start: 0.83                   # [-]
    threshold_start: 1.28                # [-]
    margin_start: 1.5                    # [-]
