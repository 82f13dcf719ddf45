# LargeHop: the paper's large hop, landing rear wheel first. Coordinates as in minihop.yaml.
# Drawn higher than the hop we want, like MiniHop: the apex of the line is at 0.88 m, so
# that passing within the 30 cm margin of the top waypoints takes a hop of about 0.55 m over
# about 0.8 m (the paper's LargeHop: 56 cm high, 80 cm long), after a 0.3 m run-up.
name: LargeHop
description: a large hop, about 56 cm high and 80 cm long, landing rear wheel first
guideline:
  type: hermite
  points:   [[0, 0, 0], [0.3, 0, 0.02], [0.7, 0, 0.88], [1.1, 0, 0.05], [1.6, 0, 0]]
  tangents: [[0.3, 0, 0], [0.25, 0, 0.8], [0.4, 0, 0], [0.3, 0, -0.6], [0.5, 0, 0]]
  samples: 1000
waypoints: 18
margin: 0.30
key_orientations:
  # waypoint 13 is on the way down (0.28 m on the line), just before landing
  - {waypoint: 13, pitch_deg: 17, threshold_deg: 25}
