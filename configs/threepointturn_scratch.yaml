# ThreePointTurn from scratch on the K-turn with its legs apart
# (stunts/threepointturn_k_apart.yaml): stage 1 of the shipped policy
# (policies/threepointturn/stage1; stage 2 is configs/threepointturn_polish.yaml on
# stunts/threepointturn_k_apart_tight.yaml). The settings of the tenth attempt's K-turn stage
# (configs/threepointturn_k9.yaml: backing up to -0.8 m/s in driving mode, the stunt-mode
# speed penalty from 1 m/s, promotion on an evaluation) with the curriculum started where a
# fresh network can learn it: 40% of the waypoints, 40% of the guideline's height, key
# thresholds doubled. Result: the full stunt after 54.7M steps, 75.0% at 65.5M. The
# WASABI-style baselines of reports/threepointturn (umv train --baseline wasabi) are trained
# with this file too.
base: threepointturn_k9.yaml
task:
  curriculum:
    height_start: 0.4                    # [-]
    length_start: 0.4                    # [-]
    threshold_start: 2                   # [-]
    height_step: 0.05                    # [-]
