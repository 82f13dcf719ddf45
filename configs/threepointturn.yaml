# ThreePointTurn's training configuration: configs/train.yaml's defaults (keys left out keep
# them) with a curriculum that also widens the margin and the key-orientation thresholds at
# the start, since a flat stunt gains nothing from the height scaling alone, and a slower
# speed range: the line reward pays for progress, so a policy rushes the 1.2 m arcs at 2 m/s
# and runs wide (recorded attempts of a 13M-step run), and triggers above 1.2 m/s failed on
# the first arc in every recorded attempt of the earlier runs.
task:
  episode:
    initial_speed: {min: 0, max: 1}      # [m/s]
  commands:
    speed: {min: -1, max: 1}             # [m/s] driving commands up to 1 m/s only
  rewards:
    speed_limit: -10                     # [s/m^2] max(v - threshold, 0)^2
    speed_limit_threshold: 1.2           # [m/s]
  curriculum:
    margin_start: 2                      # [-] margin 0.6 m at the start, 0.3 m at the end
    threshold_start: 2                   # [-] key-orientation thresholds doubled at the start
