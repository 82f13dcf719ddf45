# Backflip, second stage: configs/backflip.yaml fine-tuned from its first stage (runs/bf1),
# which climbed the curriculum from 0.6 to 0.8 in 22M steps and then hovered at 68-76%,
# below the 80% that promotes. The curriculum restarts at the first stage's level 0.8 with
# the assist it had there (80 N m x 0.5 = 40 N m, fading to none at level 1), promotes at
# 70%, and the entropy bonus is smaller (the std had stayed at 0.6 since LargeHop).
base: backflip.yaml
task:
  curriculum:
    height_start: 0.8                    # [-]
    assist_torque_start: 40              # [N m]
    promote_at: 0.7                      # [-]
ppo:
  entropy_coef: 0.002                    # [-]
