# configs/threepointturn_k8_speed.yaml with the stunt-mode speed penalty from 1.0 m/s: at
# 0.8 m/s that run was the first K-turn stage on stunts/threepointturn_k_apart.yaml to
# finish any of the 21-waypoint level 0.85 (14-22% on evaluation within 3M steps of it),
# where the same run at 0.5 m/s finished none in 12M.
base: threepointturn_k8_speed.yaml
task:
  rewards:
    stunt_speed_limit_threshold: 1.0     # [m/s]
