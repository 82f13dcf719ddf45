# ThreePointTurn as a K-turn, second stage: configs/threepointturn_k.yaml fine-tuned from the
# backing-up driving runs (runs/tpt_bw2, configs/threepointturn_backward2.yaml), keeping
# their driving commands (-0.8 to 0.5 m/s) and narrow speed kernel between the stunts, and
# promoting on an evaluation (curriculum.eval_episodes) at 50%. The first stage sat at
# level 0.5 for 22M steps finishing about 20% of its training stunts (24.5% in umv eval
# --level 0.5): 30 of 37 failures fell within 2 s of the cut stunt's end while backing up.
base: threepointturn_k.yaml
task:
  commands:
    speed: {min: -0.8, max: 0.5}         # [m/s]
  rewards:
    speed_tracking_sigma: 0.4            # [m/s]
  curriculum:
    promote_at: 0.5                      # [-]
    eval_episodes: 40                    # [-]
    eval_every: 100                      # [-]
