# ThreePointTurn as a K-turn on stunts/threepointturn_k_apart.yaml (the second arc starts at
# the second reversal point, so no place of the line asks for two things), fine-tuned from
# the committed K-turn networks (policies/unfinished/threepointturn_k), which learned the
# line up to that reversal point. At the start the stunt is cut to 14 of its 24 waypoints
# (0.58 x 24, rounded up: the second reversal point), then grows by about one waypoint per
# promotion of 0.05; the key thresholds start as the third stage's at its level 0.6.
base: threepointturn_k3.yaml
task:
  curriculum:
    height_start: 0.6                    # [-]
    length_start: 0.58                   # [-]
    threshold_start: 1.64                # [-]
    height_step: 0.05                    # [-]
    eval_episodes: 60                    # [-]
