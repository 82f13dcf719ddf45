# ThreePointTurn, tenth attempt, stage 4 (policies/threepointturn/tenth_attempt, shipped until
# the eleventh attempt): stage 3
# (configs/threepointturn_drive.yaml) still fell in 4 of 50 driving tests (`umv eval
# --driving`), and stage 2 in 8, mostly on the 2 m/s, -1.5 rad/s sharp turn, where a fall had
# cost nothing but the rewards after it. Here every failure termination (a fall, a missed
# waypoint or key orientation) costs 20 once, with 3-7 s of driving before each trigger as
# configs/threepointturn_drive_mid.yaml. Its snapshot at 44.2M steps: 92.9% at evaluation
# seed 1000, no fall in 50 driving tests; beside the run without the cost, the cost made no
# clear difference (README, Trained policies).
base: threepointturn_drive_mid.yaml
task:
  rewards:
    termination: -20                     # [-] once on a failure termination
