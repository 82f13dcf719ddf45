# configs/threepointturn_k6.yaml (from runs/tpt_k5 at level 0.8, quarter steps) with the
# stunt-mode speed penalty starting at 0.8 m/s instead of 0.5 (rewards.
# stunt_speed_limit_threshold): the fifth and sixth K-turn stages on
# stunts/threepointturn_k_apart.yaml ride the second arc at 0.4-0.7 m/s, 25-30 degrees
# behind the line's heading, and fall turning onto its 21st waypoint.
base: threepointturn_k6.yaml
task:
  rewards:
    stunt_speed_limit_threshold: 0.8     # [m/s]
