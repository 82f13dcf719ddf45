# ThreePointTurn as a K-turn: every turn is made going forward, the bike backs up straight.
# threepointturn_straight.yaml's 1.5 m forward-left arc and its straight 0.587 m run into
# the first reversal point, then 1.174 m straight back (heading held at 90 degrees), stop,
# 0.587 m straight forward and a second 1.5 m forward-left arc, ending turned 180 degrees
# with a 0.587 m run-out. Three legs and two stops, as the paper's "two-step pivot turn".
# Recorded runs of the other ThreePointTurn files back up round their arc on left lock, so
# the heading turns the wrong way and they fall: a balancing bicycle that backs up steers
# its rear, and the policies never learned it. Here the only backing up is straight, which
# driving mode does (the 50 s driving test's backward part). The line is
# threepointturn_straight.yaml's up to waypoint 12; 26 waypoints, 0.294 m apart: the arcs
# are waypoints 0-8 and 16-24, the reversal points 10 and 14.
# Headings are the line's (the motion's direction, reversed while backing up).
name: ThreePointTurn
description: K-turn - forward-left, straight on, stop; back straight up, stop; forward-left again, turned 180 degrees (1.5 m arcs)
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
    - [1.500, 1.500, 0]
    - [1.449, 1.888, 0]
    - [1.299, 2.250, 0]
    - [1.061, 2.561, 0]
    - [0.750, 2.799, 0]
    - [0.388, 2.949, 0]
    - [0.000, 3.000, 0]
    - [-0.587, 3.000, 0]
waypoints: 26
margin: 0.30
key_orientations:
  - {waypoint: 4, yaw_deg: 45, threshold_deg: 30}
  - {waypoint: 8, yaw_deg: 90, threshold_deg: 25}     # end of the first arc
  - {waypoint: 10, yaw_deg: 90, threshold_deg: 25}    # first reversal point
  - {waypoint: 12, yaw_deg: 90, threshold_deg: 25}    # backing straight up
  - {waypoint: 14, yaw_deg: 90, threshold_deg: 25}    # second reversal point
  - {waypoint: 16, yaw_deg: 90, threshold_deg: 25}    # straight forward again
  - {waypoint: 20, yaw_deg: 135, threshold_deg: 30}
  - {waypoint: 24, yaw_deg: 180, threshold_deg: 30}
  - {waypoint: 26, yaw_deg: 180, threshold_deg: 30}   # turned around
