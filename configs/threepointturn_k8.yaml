# configs/threepointturn_k6.yaml (from runs/tpt_k5 at level 0.8, quarter steps) with a
# finished stunt counting after 0.5 s upright instead of 2 s (episode.settle_s). Recorded at
# the level above the one they passed, the fifth and sixth K-turn stages on
# stunts/threepointturn_k_apart.yaml slow to 0-0.3 m/s at the last waypoint of the level they
# trained at, mid-arc, and fall riding on from there: after the last waypoint come 2 s of
# driving on random commands, mostly slow or backward (-0.8 to 0.5 m/s), which pays for
# arriving slowly.
base: threepointturn_k6.yaml
task:
  episode:
    settle_s: 0.5                        # [s]
