# ThreePointTurn's training configuration: configs/train.yaml's defaults (keys left out keep
# them) with a curriculum that also widens the margin and the key-orientation thresholds at
# the start, since a flat stunt gains nothing from the height scaling alone.
task:
  curriculum:
    margin_start: 2                      # [-] margin 0.6 m at the start, 0.3 m at the end
    threshold_start: 2                   # [-] key-orientation thresholds doubled at the start
