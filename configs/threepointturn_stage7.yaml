# ThreePointTurn's seventh stage, on stunts/threepointturn_straight.yaml (the wide arcs with
# a straight run into and out of each reversal point): fine-tuning the sixth stage's
# networks (umv train --init-from) with its settings and more time per stunt, for a line of
# 7.6 m with two stops at about 0.8 m/s.
base: threepointturn_stage6.yaml
task:
  episode:
    length_s: 25                         # [s]
    stunt_timeout_s: 15                  # [s]
