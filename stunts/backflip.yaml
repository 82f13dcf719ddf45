# Backflip: a backward flip while moving forward. The guideline is the base path of the
# two-mass model's optimal backflip (umv guideline trajopt, trajopt/) within the UMV's
# limits (the lower-body joint's 200 N m): ride in at 1.5 m/s while the boing crouches, push
# off (lift-off about 1.27 m in, at waypoint 5), turn over backward in 0.58 s of flight
# (apex 0.92 m above the start), land 2.40 m ahead (near waypoint 14) and roll on 0.4 m.
# Made by
#   umv guideline trajopt --config configs/backflip_trajopt.yaml --out stunts/backflip.csv \
#       --plot stunts/backflip_trajopt.svg
# The base pitches backward (nose up) all the way round: upright before the push-off, then
# through 90 (nose up), 180 (upside down) and 270 (nose down) degrees, in that order,
# wherever they happen (a sequence), and upright again (360 = 0) rolling out.
name: Backflip
description: a backward flip while moving forward (trajectory-optimized two-mass model)
guideline:
  type: points
  file: backflip.csv
  resample: true
waypoints: 16
margin: 0.30
key_orientations:
  - {waypoint: 4, pitch_deg: 0, threshold_deg: 30}     # upright before the push-off
  - sequence: [{pitch_deg: 90}, {pitch_deg: 180}, {pitch_deg: 270}]
    advance_deg: 25     # a target counts as met within 25 degrees
    tolerance_deg: 8    # the angle to the current target may grow 8 degrees (noise)
  - {waypoint: 16, pitch_deg: 0, threshold_deg: 30}    # upright again (360 degrees)
