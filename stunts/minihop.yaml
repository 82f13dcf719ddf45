# MiniHop: the paper's small hop. The base (frame body) rises about 32 cm over a 50 cm
# parabola-like arc, lands, and runs out 40 cm. Coordinates are the base position relative to
# where it was at the trigger: x forward, y left, z up [m] (z = 0 is the base's height when
# standing on both wheels). The key orientation asks for 17 degrees of nose-up pitch shortly
# before landing, so that the rear wheel touches first (the paper's key-orientation experiment).
name: MiniHop
description: a small hop, about 32 cm high and 50 cm long, landing rear wheel first
guideline:
  type: hermite
  # take-off, apex, landing, end of the run-out
  points:   [[0, 0, 0], [0.25, 0, 0.32], [0.5, 0, 0], [0.9, 0, 0]]
  # a parabola up to the apex (slope 2.56 at take-off); a flatter tangent at landing keeps
  # the run-out from dipping more than 4.4 cm below standing height
  tangents: [[0.25, 0, 0.64], [0.25, 0, 0], [0.25, 0, -0.3], [0.4, 0, 0]]
  samples: 1000
waypoints: 12
margin: 0.30
key_orientations:
  # waypoint 7 is on the way down, 9 cm above standing height, just before landing
  - {waypoint: 7, pitch_deg: 17, threshold_deg: 30}
