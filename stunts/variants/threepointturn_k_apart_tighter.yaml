# threepointturn_k_apart_tight.yaml with a 0.25 m margin instead of 0.30, to train on.
# Trained on the tight file from the ninth attempt's end, a policy stopped failing the
# 135-degree key (2 failures there in 100 evaluation episodes against 20) but missed more
# waypoints (28 against 14), at the reversal points (10, 14) and the first arc's end (8)
# most: it overshoots them. A smaller margin in training asks it to come closer to every
# waypoint than the evaluation's 0.30 m; evaluate on threepointturn_k_apart.yaml (umv
# eval --stunt).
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
margin: 0.25                     # threepointturn_k_apart.yaml: 0.30
key_orientations:
  - {waypoint: 4, yaw_deg: 45, threshold_deg: 30}
  - {waypoint: 8, yaw_deg: 90, threshold_deg: 25}     # end of the first arc
  - {waypoint: 10, yaw_deg: 90, threshold_deg: 25}    # first reversal point
  - {waypoint: 12, yaw_deg: 90, threshold_deg: 25}    # backing straight up
  - {waypoint: 14, yaw_deg: 90, threshold_deg: 25}    # second reversal point
  - {waypoint: 18, yaw_deg: 135, threshold_deg: 20}    # threepointturn_k_apart.yaml: 30
  - {waypoint: 22, yaw_deg: 180, threshold_deg: 30}   # end of the second arc
  - {waypoint: 24, yaw_deg: 180, threshold_deg: 30}   # turned around
