# DriftTurn with the heading observed and the key orientations weighted four times the
# default: configs/driftturn_heading.yaml plus task.rewards.key_orientation 20. The third
# stage's failures are mostly those two yaw keys (500 evaluation episodes: 119 at
# waypoint 12, over-turned, 85 at waypoint 9, under-turned, of 237); the default weight 5
# pays at most 5 exp(-theta) when a key is met.
base: driftturn_heading.yaml
task:
  rewards:
    key_orientation: 20                  # [-] position-based key orientation: exp(-theta) on reaching its waypoint
