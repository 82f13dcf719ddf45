# ThreePointTurn as a K-turn, fourth stage: configs/threepointturn_k3.yaml fine-tuned from
# its committed networks (policies/unfinished/threepointturn_k) from level 0.6 on, in
# half-size steps, promoting on 60 evaluation episodes. The third stage passed level 0.6
# (the backing-up leg) at 53.4% on evaluation, then finished none at 0.7, which adds three
# waypoints at once (the second stop and the start of the second arc), and slipped back to
# 13.3% at 0.6. The factors below are the third stage's at its level 0.6.
base: threepointturn_k3.yaml
task:
  curriculum:
    height_start: 0.6                    # [-]
    length_start: 0.6                    # [-]
    threshold_start: 1.64                # [-]
    height_step: 0.05                    # [-]
    eval_episodes: 60                    # [-]
