# MiniHop without its key orientation: the paper's ablation (without it, the policy tends to
# land front wheel first, about -5 degrees of pitch). The guideline is that of minihop.yaml.
name: MiniHopNoKO
description: the MiniHop guideline without the pitch key orientation (ablation)
guideline:
  type: hermite
  points:   [[0, 0, 0], [0.25, 0, 0.32], [0.5, 0, 0], [0.9, 0, 0]]
  tangents: [[0.25, 0, 0.64], [0.25, 0, 0], [0.25, 0, -0.3], [0.4, 0, 0]]
  samples: 1000
waypoints: 12
margin: 0.30
key_orientations: []
