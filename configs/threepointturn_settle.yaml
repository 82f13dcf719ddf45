# ThreePointTurn, sixth attempt, second stage: configs/threepointturn_slow.yaml on
# stunts/threepointturn_keys.yaml, fine-tuned from its first stage (runs/tpt_keys), with a
# finished stunt counting only once the robot has not fallen for 2 s after the last waypoint
# (episode.settle_s, ours). The first stage passed the length curriculum's levels 0.4-0.5 by
# reaching the cut stunt's last waypoint while backing up and falling just after it (0.7
# falls per episode); at level 0.6 it then finished nothing.
base: threepointturn_slow.yaml
task:
  episode:
    settle_s: 2                          # [s]
