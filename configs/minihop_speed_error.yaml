# MiniHop that follows its speed commands, backing up and standing included: configs/
# train.yaml's defaults (those of the shipped policies/minihop) with the linear speed pull
# rewards.speed_error (ours) at 2 per (m/s) per second, from scratch. The shipped policy
# rides at 0.9-1.0 m/s on every leg of the driving test; narrowing the speed kernel alone
# (configs/minihop_backward.yaml) did not change that, as the narrow kernel pays nothing
# far from the command whatever the policy does, and from the driving-only stages that had
# learned to back up (configs/minihop_backward2.yaml, _backward3.yaml) it unlearned it.
task:
  rewards:
    speed_error: -2                      # [1/m]
