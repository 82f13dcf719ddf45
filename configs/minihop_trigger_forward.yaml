# configs/minihop_speed_error_narrow.yaml with stunts triggered only while riding forward
# (episode.trigger_min_speed, ours): past t_switch a hop waits until the speed command and
# the forward speed are both at least 0.5 m/s. Every stunt policy trained with triggers at
# any moment kept riding at 0.5 m/s or more when told to stand or back up; here standing and
# backing up cost no hop.
base: minihop_speed_error_narrow.yaml
task:
  episode:
    trigger_min_speed: 0.5               # [m/s]
