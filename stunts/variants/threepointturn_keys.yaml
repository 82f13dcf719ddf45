# ThreePointTurn with its heading held at every other waypoint: threepointturn_straight.yaml's
# line (1.5 m arcs, a straight 0.587 m run into and out of each reversal point, 26 waypoints
# 0.294 m apart), with position-based yaw key orientations from waypoint 4 on instead of
# three. Recorded runs on the straight file ride its straight runs with the fork still
# 0.5 rad left (the heading keeps turning), so they back up on left lock: the heading turns
# the wrong way (from 90 down to 50 degrees instead of up to 135) and they fall at waypoint
# 14. Here the heading must be within 25 degrees of the line's at waypoints 8-20: straight
# runs straight (90 at 8-12), backing up turning right-way round (112 at 14, 135 at 16-20).
# Headings are the line's (the motion's direction, reversed while backing up).
name: ThreePointTurn
description: forward-left, straight on, stop; back up straight then turning, stop; forward again, turned 180 degrees (1.5 m arcs)
guideline:
  type: polyline
  points:
    - [0.000, 0.000, 0]
    - [0.388, 0.051, 0]
    - [0.750, 0.201, 0]
    - [1.061, 0.439, 0]
    - [1.299, 0.750, 0]
    - [1.449, 1.112, 0]
    - [1.500, 1.500, 0]
    - [1.500, 2.087, 0]
    - [1.500, 1.500, 0]
    - [1.551, 1.112, 0]
    - [1.701, 0.750, 0]
    - [1.939, 0.439, 0]
    - [2.354, 0.025, 0]
    - [1.939, 0.439, 0]
    - [1.629, 0.678, 0]
    - [1.267, 0.828, 0]
    - [0.879, 0.879, 0]
    - [0.290, 0.879, 0]
waypoints: 26
margin: 0.30
key_orientations:
  - {waypoint: 4, yaw_deg: 45, threshold_deg: 30}
  - {waypoint: 8, yaw_deg: 90, threshold_deg: 25}     # end of the first arc
  - {waypoint: 10, yaw_deg: 90, threshold_deg: 25}    # first reversal point
  - {waypoint: 12, yaw_deg: 90, threshold_deg: 25}    # backed straight up
  - {waypoint: 14, yaw_deg: 112, threshold_deg: 25}   # backing up round the arc
  - {waypoint: 16, yaw_deg: 135, threshold_deg: 25}   # end of the backing-up arc
  - {waypoint: 18, yaw_deg: 135, threshold_deg: 25}   # second reversal point
  - {waypoint: 20, yaw_deg: 135, threshold_deg: 25}   # straight out again
  - {waypoint: 22, yaw_deg: 157, threshold_deg: 30}
  - {waypoint: 24, yaw_deg: 180, threshold_deg: 30}
  - {waypoint: 26, yaw_deg: 180, threshold_deg: 30}   # turned around
