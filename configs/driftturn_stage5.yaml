# DriftTurn's fifth stage: configs/driftturn_stage3.yaml (the full stunt on a floor of friction
# 0.4-0.6, fine-tuned from the second stage) plus a penalty of 10 on every failure
# termination. Stage 3 plateaued at 76-78% success in training from 2M to 22M steps with the
# action std at 0.11; a failed yaw key or a fall then only cost the rest of the episode.
base: driftturn_stage3.yaml
task:
  rewards:
    termination: -10                     # [-] once on a failure termination
