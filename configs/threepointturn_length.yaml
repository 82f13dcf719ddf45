# ThreePointTurn leg by leg (curriculum.length_start, ours), on
# stunts/threepointturn_straight.yaml: configs/threepointturn_heading.yaml (stage 7 with the
# heading observed and the action std kept at 0.3 or more), fine-tuned from the seventh
# stage's networks (umv train --init-from), with the stunt cut to its first 11 of 26
# waypoints at level 0.4 (to just past the first reversal point) and growing back to all 26
# at level 1. The seventh stage falls on the way to waypoint 16, the end of the backing-up
# arc, and never finished a stunt, so its runs earned no stunt-success reward at all.
base: threepointturn_heading.yaml
task:
  curriculum:
    length_start: 0.4                    # [-] fraction of the waypoints kept at the start, all at the end
