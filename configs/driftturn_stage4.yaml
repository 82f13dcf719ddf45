# DriftTurn's fourth stage: fine-tuning the third stage's networks (umv train --init-from)
# with its settings plus the penalty on the fork target beyond the fork's stops. The third
# stage's policy (78.9% in umv eval) holds the fork at its 0.7 rad stop through 98-100% of
# waypoints 4-10 of the turn (recorded attempts): a mean fork action parked beyond the stop
# gets no gradient from the physics, and the penalty gives it one.
base: driftturn_stage3.yaml
task:
  rewards:
    fork_target_limit: -2                # [1/(rad^2 s)]
