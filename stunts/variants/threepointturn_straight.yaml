# ThreePointTurn with straight stops: threepointturn_wide.yaml's 1.5 m arcs, with a straight
# 0.587 m run into each reversal point and back out of it, as one backs a bike: finish the
# arc, roll straight on, stop, back straight up, then turn. Recorded attempts on the wide
# arcs stop at the end of the first arc with the fork at its 0.7 rad stop (a track-stand on
# full lock), back up on full lock and fall; the straight runs ask for the fork straight
# before each stop and after it. With a 0.3 m margin a shorter run would be skipped: the
# waypoint at the far end must be reached within the margin, so the bike rolls at least
# 0.29 m past the arc. Every corner is a waypoint (26 waypoints, 0.294 m apart): the arcs end
# at 8 and 16, the reversal points are 10 and 18, the runs back end at 12 and 20.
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
  - {waypoint: 10, yaw_deg: 90, threshold_deg: 40}    # first reversal point
  - {waypoint: 18, yaw_deg: 135, threshold_deg: 40}   # second reversal point
  - {waypoint: 26, yaw_deg: 180, threshold_deg: 30}   # turned around
