# ThreePointTurn, tenth attempt, stage 3 (policies/threepointturn/tenth_attempt/stage3): stage 2
# (policies/threepointturn/tenth_attempt/stage2,
# 94.0%, 4 falls in 10 driving tests, 3 of them on the 2 m/s sharp turn) fine-tuned with longer
# driving between the stunts (4-10 s before each trigger instead of 2-5), so that more of
# its training is driving on random commands; everything else as configs/threepointturn_lowlr.yaml.
base: threepointturn_lowlr.yaml
task:
  episode:
    switch_s:
      min: 4                             # [s] driving time before a stunt is triggered (t_switch), lower end
      max: 10                            # [s] driving time before a stunt is triggered (t_switch), upper end
