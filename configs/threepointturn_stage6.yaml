# ThreePointTurn's sixth stage, on stunts/threepointturn_wide.yaml: fine-tuning the fifth
# stage's networks (umv train --init-from) with its settings and a lower speed limit. The
# fifth stage's policy stops at the first reversal point and backs up, but at 1.0-1.4 m/s,
# and falls at the end of the backing-up leg in 38 of 50 attempts (recorded: the lean grows
# from 5 to 25 degrees while it backs up with the fork at its stop); the driving test's
# backing-up legs, which the shipped policies ride, are at 0.5 and 0.8 m/s.
base: threepointturn_stage5.yaml
task:
  rewards:
    speed_limit: -20                     # [s/m^2] max(v - threshold, 0)^2
    speed_limit_threshold: 0.8           # [m/s]
