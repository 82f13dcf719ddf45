# Backing up, balanced: driving-only training with speed commands from -0.8 to 0.5 m/s, from
# the K-turn run (runs/tpt_k, configs/threepointturn_k.yaml). No policy so far backs up:
# in the 50 s driving test the shipped MiniHop policy's speed error is 1.81 m/s on the
# -0.8 m/s leg and 1.00 on the track-stand (it rides on forward at about 1 m/s), and the
# K-turn run's attempts fall within a second of backing up straight, steering the fork
# onto its left stop as the lean grows. The K-turn asks for 1.174 m of backing up.
base: threepointturn_k.yaml
task:
  commands:
    speed: {min: -0.8, max: 0.5}         # [m/s]
runner:
  driving_only: true
