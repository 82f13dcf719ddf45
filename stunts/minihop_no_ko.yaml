# MiniHop without its key orientation: the paper's ablation (without it, the policy tends to
# land front wheel first, about -5 degrees of pitch). The guideline is that of minihop.yaml.
name: MiniHopNoKO
description: the MiniHop guideline without the pitch key orientation (ablation)
guideline:
  type: hermite
  points:   [[0, 0, 0], [0.3, 0, 0.02], [0.55, 0, 0.5], [0.85, 0, 0.05], [1.25, 0, 0]]
  tangents: [[0.3, 0, 0], [0.2, 0, 0.5], [0.3, 0, 0], [0.3, 0, -0.42], [0.4, 0, 0]]
  samples: 1000
waypoints: 16
margin: 0.30
key_orientations: []
