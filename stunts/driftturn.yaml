# DriftTurn: a 90-degree left turn on a radius of 0.6 m (tighter than the UMV's turning
# circle, so the rear wheel has to slide), then a 0.4 m run-out heading left (+y). The yaw
# key orientation at the end asks for the full 90 degrees of heading change.
name: DriftTurn
description: a drift turn of about 90 degrees to the left on a 0.6 m radius
guideline:
  type: hermite
  # start, end of the quarter circle, end of the run-out
  points:   [[0, 0, 0], [0.6, 0.6, 0], [0.6, 1.0, 0]]
  # tangent length 1.0 (about 1.66 times the radius) makes the first segment a quarter circle
  tangents: [[1.0, 0, 0], [0, 1.0, 0], [0, 0.4, 0]]
  samples: 1000
waypoints: 12
margin: 0.30
key_orientations:
  - {waypoint: 12, yaw_deg: 90, threshold_deg: 30}
