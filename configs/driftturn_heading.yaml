# DriftTurn with the heading observed (task.observations.heading, ours): configs/driftturn_stage3.yaml
# (the full stunt on a floor of friction 0.4-0.6) fine-tuned from the third stage's networks
# (umv train --init-from), whose actor gains two inputs, the sine and cosine of its heading
# in the trigger frame, at zero weight. The third stage's failures are yaw keys missed by
# under-turning at waypoint 9 and over-turning at waypoint 12; the paper's actor sees its
# position in the trigger frame but not its heading, so it cannot tell how far it has turned.
# The third stage's action std had collapsed to 0.11 and a first try with the heading alone
# stayed at 77% in training over 8M steps: ppo.min_noise_std keeps it at 0.2 or more.
base: driftturn_stage3.yaml
task:
  observations:
    heading: true                        # [-] actor also sees sin, cos of its heading in the trigger frame (ours)
ppo:
  min_noise_std: 0.2                     # [-] the source's std had collapsed (see above)
