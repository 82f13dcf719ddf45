# ThreePointTurn: straight segments drawn by hand (a polyline). Forward and left until facing
# left (+y), back up while turning further, then forward again, ending turned 180 degrees and
# about 0.84 m to the left of the start: a turn in less room than the UMV's turning circle.
# All seven segments are 0.6 m long, so with 14 waypoints (0.3 m apart) every corner is a
# waypoint: the reversal at waypoint 6 and the end of backing up at waypoint 8.
name: ThreePointTurn
description: forward-left, back up while turning, forward again, ending turned 180 degrees
guideline:
  type: polyline
  points:
    - [0, 0, 0]
    - [0.6, 0, 0]        # forward
    - [1.08, 0.36, 0]    # forward, turning left
    - [1.08, 0.96, 0]    # facing left (+y): stop here and reverse
    - [1.44, 0.48, 0]    # backing up while the heading keeps turning left (to about 127)
    - [0.96, 0.84, 0]    # forward again, turning left
    - [0.36, 0.84, 0]    # facing back (-x)
    - [-0.24, 0.84, 0]   # straight on, turned 180 degrees
waypoints: 14
margin: 0.30
key_orientations:
  - {waypoint: 6, yaw_deg: 90, threshold_deg: 40}     # at the reversal point
  - {waypoint: 8, yaw_deg: 127, threshold_deg: 40}    # where backing up ends
  - {waypoint: 14, yaw_deg: 180, threshold_deg: 30}   # turned around
