# Backflip (provisional): a hand-drawn Hermite loop in the x-z plane. Forward, up and
# backward over the top (0.8 m above standing height), down, then forward again, landing
# about 0.6 m ahead of the trigger point. A later issue replaces this guideline with a
# trajectory-optimized one (type: points, file: backflip.csv).
# The base pitches backward (nose up) all the way round: upright at the start, then through
# 90 (nose up), 180 (upside down) and 270 (nose down) degrees, in that order, wherever they
# happen (a sequence), and upright again (360 = 0) at the end.
name: Backflip
description: a backward flip while moving forward (provisional hand-drawn loop)
guideline:
  type: hermite
  # start, right side of the loop, top, left side, landing, end of the run-out
  points:   [[0, 0, 0], [0.6, 0, 0.4], [0.35, 0, 0.8], [0.1, 0, 0.4], [0.6, 0, 0], [1.0, 0, 0]]
  tangents: [[0.8, 0, 0], [0, 0, 0.8], [-0.8, 0, 0], [0, 0, -0.8], [0.8, 0, 0], [0.4, 0, 0]]
  samples: 1000
waypoints: 16
margin: 0.30
key_orientations:
  - {waypoint: 1, pitch_deg: 0, threshold_deg: 30}     # upright when the flip starts
  - sequence: [{pitch_deg: 90}, {pitch_deg: 180}, {pitch_deg: 270}]
    advance_deg: 25     # a target counts as met within 25 degrees
    tolerance_deg: 8    # the angle to the current target may grow 8 degrees (noise)
  - {waypoint: 16, pitch_deg: 0, threshold_deg: 30}    # upright again (360 degrees)
