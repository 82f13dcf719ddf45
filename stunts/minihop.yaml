# MiniHop: the paper's small hop, landing rear wheel first. Coordinates are the base position
# relative to where it was at the trigger: x forward, y left, z up [m] (z = 0 is the base's
# height when standing on both wheels).
#
# The line is drawn higher than the hop we want (the paper's "physically infeasible
# guideline" handled by the 30 cm margin): its apex is at 0.5 m, so that passing within the
# margin of the top waypoints takes a real hop of about 0.25-0.3 m over about 0.5 m (the paper's
# MiniHop: 32 cm high, 50 cm long). A line drawn at 0.32 m would let a 0.08 m bump pass. A
# 0.3 m run-up comes first, so the robot has room to prepare the jump whatever its speed at
# the trigger. The key orientation asks for 17 degrees of nose-up pitch on the way down, so
# that the rear wheel touches first (the paper's key-orientation experiment).
name: MiniHop
description: a small hop, about 32 cm high and 50 cm long, landing rear wheel first
guideline:
  type: hermite
  # start, take-off, apex, landing, end of the run-out
  points:   [[0, 0, 0], [0.3, 0, 0.02], [0.55, 0, 0.5], [0.85, 0, 0.05], [1.25, 0, 0]]
  tangents: [[0.3, 0, 0], [0.2, 0, 0.5], [0.3, 0, 0], [0.3, 0, -0.42], [0.4, 0, 0]]
  samples: 1000
waypoints: 16
margin: 0.30
key_orientations:
  # waypoint 11 is on the way down (0.19 m on the line): reached when the base is about
  # 0.1-0.2 m up, just before the rear wheel lands
  - {waypoint: 11, pitch_deg: 17, threshold_deg: 25}
