# configs/threepointturn_k6.yaml (from runs/tpt_k5 at level 0.8, quarter steps) with the
# stunt-mode speed penalty starting at 1.0 m/s instead of 0.5 (rewards.
# stunt_speed_limit_threshold). At 0.8 m/s (configs/threepointturn_k8_speed.yaml) a run from
# the same start was the first K-turn stage on stunts/threepointturn_k_apart.yaml to finish
# any of the 21-waypoint level 0.85 (14-22% on evaluation within 3M steps of it), where the
# same run at 0.5 m/s finished none in 12M.
base: threepointturn_k6.yaml
task:
  rewards:
    stunt_speed_limit_threshold: 1.0     # [m/s]
