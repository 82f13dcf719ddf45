# ThreePointTurn's third stage: fine-tuning the second stage's networks (umv train --init-from)
# with the margin kept at the file's 0.3 m from the first level on. With the 0.6 m margin of
# the earlier stages, a forward U-turn reaches every waypoint of the backing-up leg (they all
# lie within 0.6 m of one spot), so the wide margin paid for never reversing; at 0.3 m the
# line reward toward waypoints 8 and 9 points backward. The key-orientation thresholds still
# start doubled. The entropy bonus is back (the std stays under ppo.max_noise_std): the
# policy has to find reversing, which the second stage never did.
base: threepointturn.yaml
task:
  curriculum:
    margin_start: 1                      # [-] the file's margin at every level
