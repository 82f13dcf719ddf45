# ThreePointTurn with the heading observed (task.observations.heading, ours), on
# stunts/threepointturn_straight.yaml: configs/threepointturn_stage7.yaml fine-tuned from the
# seventh stage's networks (umv train --init-from), whose actor gains two inputs, the sine
# and cosine of its heading in the trigger frame, at zero weight. The seventh stage backs up
# from the first reversal point with the fork still on full lock and turns the wrong way; its
# first and third legs pass within 0.07 m of each other, so its position alone does not say
# which leg it is on. The seventh stage's action std had collapsed to 0.06 and a first try
# with the heading alone finished nothing in 8M steps: ppo.min_noise_std keeps it at 0.3 or more.
base: threepointturn_stage7.yaml
task:
  observations:
    heading: true                        # [-] actor also sees sin, cos of its heading in the trigger frame (ours)
ppo:
  min_noise_std: 0.3                     # [-] the source's std had collapsed (see above)
