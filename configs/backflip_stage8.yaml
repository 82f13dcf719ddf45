# Backflip, eighth stage: configs/backflip_stage7.yaml fine-tuned from its committed
# networks (policies/unfinished/backflip/stage7: 21.6% in umv eval --level 0.9875, 3.0% at
# level 1) from level 0.9875 on, in half-size steps (the assist 2.5, 1.25 and 0 N m, the
# margin factor 1.125, 1.0625 and 1), promoting on the evaluation at 30%. The seventh stage
# evaluated 22-45% at 0.9875 for 60M steps and never reached its 50%, so it never trained
# at level 1, where its rare flips are.
base: backflip_stage7.yaml
task:
  curriculum:
    height_start: 0.9875                 # [-]
    height_step: 0.00625                 # [-]
    assist_torque_start: 2.5             # [N m] stage 7's at its level 0.9875
    margin_start: 1.125                  # [-] stage 7's at its level 0.9875
    threshold_start: 1.125               # [-] stage 7's at its level 0.9875
    promote_at: 0.3                      # [-]
