# ThreePointTurn from scratch on the K-turn with its legs apart
# (stunts/threepointturn_k_apart.yaml), for the comparison report (reports/threepointturn):
# the settings of the shipped policy's K-turn stage (configs/threepointturn_k9.yaml: backing
# up to -0.8 m/s in driving mode, the stunt-mode speed penalty from 1 m/s, promotion on an
# evaluation) with the curriculum started where a fresh network can learn it: 40% of the
# waypoints, 40% of the guideline's height, key thresholds doubled. The WASABI-style
# baselines (umv train --baseline wasabi) are trained with this file too.
base: threepointturn_k9.yaml
task:
  curriculum:
    height_start: 0.4                    # [-]
    length_start: 0.4                    # [-]
    threshold_start: 2                   # [-]
    height_step: 0.05                    # [-]
