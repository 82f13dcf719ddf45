# threepointturn_k_apart.yaml to train on, with the 135-degree key held to 20 degrees
# instead of 30. An earlier policy (81.2% of the full stunt, in git history)
# fails most often there: recorded at evaluation seed 3000 (40 episodes), 13 of its 24
# failures are this key, met on entering waypoint 18's margin at about (1.2, 1.7) m heading
# 92-105 degrees, where the line heads about 123: it turns late, just short of the 105
# degrees the key asks. Training against
# 20 degrees asks for a margin there; evaluate on threepointturn_k_apart.yaml (umv eval
# --stunt). Everything else, line and keys, is threepointturn_k_apart.yaml's.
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
  - {waypoint: 18, yaw_deg: 135, threshold_deg: 20}    # threepointturn_k_apart.yaml: 30
  - {waypoint: 22, yaw_deg: 180, threshold_deg: 30}   # end of the second arc
  - {waypoint: 24, yaw_deg: 180, threshold_deg: 30}   # turned around
