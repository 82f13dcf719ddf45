# ThreePointTurn's fifth stage, on stunts/threepointturn_wide.yaml: fine-tuning (umv train
# --init-from) the networks of a run of configs/threepointturn_stage4.yaml on the wide arcs
# (itself from the fourth stage), with those settings plus a penalty on the fork target
# beyond the fork's stops. Recorded attempts of that run hold the fork at its 0.7 rad stop
# through 97-99% of the end of the first leg and the backing-up leg, where the bike turns on
# a 0.95 m radius instead of the arc's 1.5 m and falls backing up, steered the wrong way. The
# fork target can reach 1.5 rad (scale 0.5 x clip 3); a mean action parked beyond the stop
# gets no gradient from the physics, and the penalty gives it one.
base: threepointturn_stage4.yaml
task:
  rewards:
    fork_target_limit: -2                # [1/(rad^2 s)] a target 0.8 rad past a stop: -1.28 per second
