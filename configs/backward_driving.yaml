# Driving-only pretraining with backward and standing commands only (speed in [-1, 0] m/s):
# the first stage of the ThreePointTurn attempt (policies/unfinished/threepointturn).
# configs/train.yaml's defaults for every key left out.
task:
  commands:
    speed: {min: -1, max: 0}
runner:
  driving_only: true
