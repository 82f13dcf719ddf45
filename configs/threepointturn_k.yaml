# ThreePointTurn as a K-turn (stunts/threepointturn_k.yaml, seventh attempt): the sixth
# attempt's last stage (configs/threepointturn_promote.yaml, runs/tpt_p) fine-tuned on the
# K-turn file from the length curriculum's level 0.5 that it had reached on
# threepointturn_keys.yaml, whose line and keys are the K-turn's up to waypoint 12: the
# first 13 of 26 waypoints kept at 0.5, all of them at 1.
base: threepointturn_promote.yaml
task:
  curriculum:
    height_start: 0.5                    # [-]
    length_start: 0.5                    # [-]
    threshold_start: 1.8                 # [-] as the sixth attempt's at its level 0.5
