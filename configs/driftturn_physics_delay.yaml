# DriftTurn with the action delay counted in physics steps (task.randomization.action_delay_unit
# physics: U{0, 1} x 5 ms instead of U{0, 1} x 20 ms), IsaacLab's DelayedPDActuator's unit;
# the paper's table says "U[0, 1] steps". configs/driftturn_heading.yaml otherwise (the full
# stunt on a floor of friction 0.4-0.6, the heading observed, the action std kept at 0.2 or
# more), fine-tuned from that run's networks (umv train --init-from). The heading run's policy
# succeeds in 74-77% of 500 evaluation episodes' stunts with the 20 ms delay and 92.6% with
# the 5 ms one (umv eval --task-override).
base: driftturn_heading.yaml
task:
  randomization:
    action_delay_unit: "physics"         # [-] policy (0 or 20 ms) or physics (0 or 5 ms) steps
