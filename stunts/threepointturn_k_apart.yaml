# ThreePointTurn as a K-turn whose legs never ask for two things in one place.
# variants/threepointturn_k.yaml's second forward leg runs 0.587 m straight up the line it backed
# down, then turns left where its first leg ran straight on into the first reversal point:
# the same position, the same heading and the same forward motion, once to be ridden
# straight and stopped, once to be turned. A policy sees its position, heading, joint and
# wheel velocities, not its progress, so it cannot tell them apart; recorded at curriculum
# level 0.7, a K-turn policy reached the second arc's second waypoint and then stopped and
# backed up again, as its first leg does there (runs/tpt_k4). Here the second forward-left
# arc starts at the second reversal point: it crosses the first arc once, where both turn
# left alike, and passes 0.12 m and 23 degrees from the first leg's straight run.
# The line and keys are variants/threepointturn_k.yaml's up to waypoint 14 (the second reversal
# point), so a K-turn policy trained on that part carries over; 24 waypoints, 0.294 m apart:
# the arcs are waypoints 0-8 and 14-22, the reversal points 10 and 14.
# Headings are the line's (the motion's direction, reversed while backing up).
name: ThreePointTurn
description: K-turn - forward-left, straight on, stop; back straight up, stop; forward-left from there, turned 180 degrees (1.5 m arcs)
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
    - [1.500, 0.913, 0]
    - [1.449, 1.301, 0]
    - [1.299, 1.663, 0]
    - [1.061, 1.974, 0]
    - [0.750, 2.212, 0]
    - [0.388, 2.362, 0]
    - [0.000, 2.413, 0]
    - [-0.587, 2.413, 0]
waypoints: 24
margin: 0.30
key_orientations:
  - {waypoint: 4, yaw_deg: 45, threshold_deg: 30}
  - {waypoint: 8, yaw_deg: 90, threshold_deg: 25}     # end of the first arc
  - {waypoint: 10, yaw_deg: 90, threshold_deg: 25}    # first reversal point
  - {waypoint: 12, yaw_deg: 90, threshold_deg: 25}    # backing straight up
  - {waypoint: 14, yaw_deg: 90, threshold_deg: 25}    # second reversal point
  - {waypoint: 18, yaw_deg: 135, threshold_deg: 30}
  - {waypoint: 22, yaw_deg: 180, threshold_deg: 30}   # end of the second arc
  - {waypoint: 24, yaw_deg: 180, threshold_deg: 30}   # turned around
