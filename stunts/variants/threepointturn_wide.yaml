# ThreePointTurn on wider arcs: turn around in three legs, as a car does in a narrow street:
# forward while turning left, back up while the heading keeps turning left, forward again,
# ending turned 180 degrees. Coordinates as in minihop.yaml (base position in the trigger
# frame, z up). As threepointturn.yaml, with every leg an arc of 1.5 m radius instead of
# 1.2 m, points every 15 degrees of heading. A bike balances by steering: on the 1.2 m arcs
# the trained policies held the fork at its 0.7 rad stop through 86-97% of the first leg and
# the start of the backing-up leg (recorded attempts) and fell backing up with no steering
# left to catch the lean; a 1.5 m arc needs about 0.52 rad (atan(0.8 / 1.5) / cos 20 deg).
# The final straight (0.587 m) puts the two reversal points on waypoints 8 and 12 (18
# waypoints, 0.294 m apart).
name: ThreePointTurn
description: forward-left, back up while turning, forward again, ending turned 180 degrees (1.5 m arcs)
guideline:
  type: polyline
  points:
    - [0.000, 0.000, 0]
    - [0.388, 0.051, 0]  # leg 1: forward, turning left
    - [0.750, 0.201, 0]
    - [1.061, 0.439, 0]
    - [1.299, 0.750, 0]
    - [1.449, 1.112, 0]
    - [1.500, 1.500, 0]  # facing left (+y): stop here and reverse (waypoint 8)
    - [1.551, 1.112, 0]  # leg 2: backing up, the heading turning on to 135
    - [1.701, 0.750, 0]
    - [1.939, 0.439, 0]  # stop, forward again (waypoint 12)
    - [1.629, 0.678, 0]  # leg 3: forward, turning left to 180
    - [1.267, 0.828, 0]
    - [0.879, 0.879, 0]  # facing back (-x)
    - [0.291, 0.879, 0]  # straight on, turned 180 degrees
waypoints: 18
margin: 0.30
key_orientations:
  - {waypoint: 8, yaw_deg: 90, threshold_deg: 40}     # at the reversal point
  - {waypoint: 12, yaw_deg: 135, threshold_deg: 40}   # where backing up ends
  - {waypoint: 18, yaw_deg: 180, threshold_deg: 30}   # turned around
