# configs/threepointturn_k5.yaml from its run's networks at its level 0.8 (19 of the 24
# waypoints), in quarter steps of 0.025 (about one waypoint each). That run passed 0.7, 0.75
# and 0.8 (one waypoint each) within 4.5M steps of each, then finished none at 0.85, which adds
# two; the key thresholds start as that run's at 0.8.
base: threepointturn_k5.yaml
task:
  curriculum:
    height_start: 0.8                    # [-]
    length_start: 0.79                   # [-]
    threshold_start: 1.32                # [-]
    height_step: 0.025                   # [-]
