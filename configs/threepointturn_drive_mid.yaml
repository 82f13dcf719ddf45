# ThreePointTurn, after stage 3 (configs/threepointturn_drive.yaml): 3-7 s of driving before
# each trigger, between stage 2's 2-5 s (94.0%, 8 falls in 50 driving tests) and stage 3's
# 4-10 s, so that more of the training is the stunt again without losing the driving. Run
# from stage 3 side by side with configs/threepointturn_drive_fall.yaml (README, Trained
# policies): snapshots 90.2-94.7% at evaluation seed 2000, 0-5 falls in 50 driving tests.
base: threepointturn_lowlr.yaml
task:
  episode:
    switch_s:
      min: 3                             # [s] driving time before a stunt is triggered (t_switch), lower end
      max: 7                             # [s] driving time before a stunt is triggered (t_switch), upper end
