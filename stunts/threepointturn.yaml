# ThreePointTurn: turn around in three legs, as a car does in a narrow street: forward while
# turning left, back up while the heading keeps turning left, forward again, ending turned
# 180 degrees. Coordinates as in minihop.yaml (base position in the trigger frame, z up).
# Every leg is an arc of 1.2 m radius: the UMV's tightest turn (0.7 rad of steering on a
# 0.8 m wheelbase with 20 degrees of rake) is about 1.0 m, and a bike balancing at low speed
# needs some room. Points every 15 degrees of heading. variants/threepointturn_wide.yaml draws the same
# turn on 1.5 m arcs (trained policies held the fork at its stop on these).
name: ThreePointTurn
description: forward-left, back up while turning, forward again, ending turned 180 degrees
guideline:
  type: polyline
  points:
    - [0.000, 0.000, 0]
    - [0.311, 0.041, 0]  # leg 1: forward, turning left
    - [0.600, 0.161, 0]
    - [0.849, 0.351, 0]
    - [1.039, 0.600, 0]
    - [1.159, 0.889, 0]
    - [1.200, 1.200, 0]  # facing left (+y): stop here and reverse
    - [1.241, 0.889, 0]  # leg 2: backing up, the heading turning on to 135
    - [1.361, 0.600, 0]
    - [1.551, 0.351, 0]  # stop, forward again
    - [1.303, 0.542, 0]  # leg 3: forward, turning left to 180
    - [1.014, 0.662, 0]
    - [0.703, 0.703, 0]  # facing back (-x)
    - [0.103, 0.703, 0]  # straight on, turned 180 degrees
waypoints: 14
margin: 0.30
key_orientations:
  - {waypoint: 6, yaw_deg: 90, threshold_deg: 40}     # at the reversal point
  - {waypoint: 9, yaw_deg: 135, threshold_deg: 40}    # where backing up ends
  - {waypoint: 14, yaw_deg: 180, threshold_deg: 30}   # turned around
