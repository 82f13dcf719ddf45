# LargeHop: the paper's larger hop. The base rises about 56 cm over an 80 cm arc, lands and
# runs out 50 cm. Same conventions as minihop.yaml; the nose-up key orientation before
# landing asks for a rear-wheel-first landing.
name: LargeHop
description: a large hop, about 56 cm high and 80 cm long, landing rear wheel first
guideline:
  type: hermite
  # take-off, apex, landing, end of the run-out
  points:   [[0, 0, 0], [0.4, 0, 0.56], [0.8, 0, 0], [1.3, 0, 0]]
  # a parabola up to the apex (slope 2.8 at take-off), a flatter tangent at landing
  tangents: [[0.4, 0, 1.12], [0.4, 0, 0], [0.4, 0, -0.35], [0.5, 0, 0]]
  samples: 1000
waypoints: 14
margin: 0.30
key_orientations:
  # waypoint 9 is on the way down, 14 cm above standing height
  - {waypoint: 9, pitch_deg: 17, threshold_deg: 30}
