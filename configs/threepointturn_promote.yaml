# ThreePointTurn, sixth attempt, third stage: configs/threepointturn_settle.yaml fine-tuned
# from its second stage (runs/tpt_settle), promoting at 70% with the action std kept at 0.2
# or more instead of 0.3. The second stage finished 70-75% of its training stunts at level
# 0.4 for 8M steps, short of the 80% that promotes, while umv eval --level 0.4 (the mean
# action) gave 92.3%: the exploration noise held the curriculum back.
base: threepointturn_settle.yaml
task:
  curriculum:
    promote_at: 0.7                      # [-]
ppo:
  min_noise_std: 0.2                     # [-]
