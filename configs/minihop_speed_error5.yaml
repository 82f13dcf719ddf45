# configs/minihop_speed_error_narrow.yaml's run fine-tuned at the full stunt with the
# linear speed pull 2.5 times stronger: -5 per (m/s) per second. At -2 it hopped (96.1% in
# umv eval after 19M steps) and tracked forward speeds better than the shipped MiniHop, but
# still rolled forward at 0.7 m/s when told to stand or to back up.
base: minihop_speed_error_narrow.yaml
task:
  rewards:
    speed_error: -5                      # [1/m]
  curriculum:
    height_start: 1                      # [-] the full stunt, as the run it starts from
