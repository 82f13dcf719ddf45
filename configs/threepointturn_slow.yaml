# ThreePointTurn slowly (sixth attempt): configs/threepointturn_length.yaml (leg by leg, the
# heading observed, the action std kept at 0.3 or more), with the speed penalty starting at
# 0.5 m/s in stunt mode only (rewards.stunt_speed_limit_threshold, ours) and weighted so that
# the line reward's 10 per metre stops paying at about 0.55 m/s: 10 = 2 * 100 * (v - 0.5).
# The recorded attempts back up round the arc at 0.8-1.4 m/s and fall; driving mode backs
# up turning at 0.5 m/s without a fall. 7.6 m of line at 0.55 m/s, with two stops, needs
# more than the 15 s the seventh stage gave a stunt. Driving keeps its 1.2 m/s threshold
# (commands go up to 1 m/s).
base: threepointturn_length.yaml
task:
  episode:
    length_s: 35                         # [s]
    stunt_timeout_s: 25                  # [s]
  rewards:
    speed_limit: -100                    # [s/m^2] max(v - threshold, 0)^2
    speed_limit_threshold: 1.2           # [m/s] driving mode
    stunt_speed_limit_threshold: 0.5     # [m/s] stunt mode
