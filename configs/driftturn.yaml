# DriftTurn's training configuration: configs/train.yaml's defaults (keys left out keep them)
# except two things.
# - A slippery floor: friction scaled by 0.3-0.6 (tyres sideways mu 0.3-0.6 instead of 0.7-1.5).
#   On the default floor the 0.6 m turn is within the tyres' grip: a policy trained there
#   (level 0.9 of the curriculum, 19M steps) turned by hopping round with its rear tyre
#   sliding 1 mm (peak 0.04 m/s), no drift. umv eval uses the policy's own task
#   configuration, so it evaluates on the same floor.
# - A curriculum that starts with a wider margin and much wider yaw keys, as for
#   ThreePointTurn: a flat stunt gains nothing from the height scaling alone.
task:
  randomization:
    friction: {enabled: true, min: 0.3, max: 0.6}  # [-] friction coefficient scale
  curriculum:
    margin_start: 2                      # [-] margin 0.6 m at the start, 0.3 m at the end
    threshold_start: 3.5                 # [-] yaw keys 87.5 and 52.5 degrees at the start, 25 and 15 at the end
