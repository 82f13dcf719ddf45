# DriftTurn: a 90-degree left turn on a radius of 0.6 m (tighter than the UMV's turning
# circle, about 1.0 m: the rear wheel has to slide, on a floor slippery enough for it, see
# policies/driftturn/stage1/config.yaml), then a 0.4 m run-out heading left (+y). Two yaw keys ask for the full 90 degrees of heading change: one where the quarter
# circle ends and a tighter one at the end. (With only the end key at 30 degrees, a policy
# learned in 4M steps cut the corner on a wide arc and ended 63 degrees round, its rear tyre
# sliding 6 mm: no drift.)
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
  - {waypoint: 9, yaw_deg: 90, threshold_deg: 25}
  - {waypoint: 12, yaw_deg: 90, threshold_deg: 15}
