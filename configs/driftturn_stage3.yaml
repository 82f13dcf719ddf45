# DriftTurn's third stage: fine-tuning the second stage's networks (umv train --init-from)
# as configs/driftturn_finetune.yaml does, at the full stunt (no curriculum) and on a floor
# of friction 0.4-0.6 instead of 0.3-0.6. The second stage's policy, evaluated without
# domain randomization on fixed floors, succeeds in 78.5% of the stunts at friction 0.3 (and
# falls 11 times in 40 episodes) against 96.6% at 0.45 and 92.4% at 0.6; the rear tyre still
# slides at 0.4-0.6 (peak 0.8 m/s, slip angle 17 degrees).
base: driftturn_finetune.yaml
task:
  randomization:
    friction: {enabled: true, min: 0.4, max: 0.6}  # [-] friction coefficient scale
  curriculum:
    height_start: 1                      # [-] no curriculum: the stunt file from the start
    margin_start: 1                      # [-] (no widening either)
    threshold_start: 1                   # [-]
