# ThreePointTurn, tenth attempt, last stage: the polish (configs/threepointturn_polish.yaml)
# on stunts/threepointturn_k_apart_tight.yaml continued with a learning rate of 3e-5
# instead of 1e-4. At 1e-4 the tight run's evaluation swung between 80.5% and 88.6% (seed
# 2000, 200 episodes) from one 8M-step snapshot to the next; a smaller step is to hold it
# near the top of that range.
base: threepointturn_polish.yaml
ppo:
  learning_rate: 3.0e-5                  # [-] initial learning rate
