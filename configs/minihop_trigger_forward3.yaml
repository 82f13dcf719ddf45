# configs/minihop_backward3.yaml (MiniHop from the driving-only stage that backs up,
# runs/tpt_bw3) with stunts triggered only while riding forward (episode.trigger_min_speed,
# ours): a hop waits past t_switch until the speed command and the forward speed are both at
# least 0.5 m/s. Without it, that run unlearned backing up within 21M steps of hop training.
base: minihop_backward3.yaml
task:
  episode:
    trigger_min_speed: 0.5               # [m/s]
