# Backflip, seventh stage (in place of the sixth): configs/backflip_stage6.yaml from the same
# fourth-stage networks (policies/unfinished/backflip), with the success worth 40 instead
# of 10 and the curriculum promoting on an evaluation (curriculum.eval_episodes, ours: 60
# episodes of umv eval's protocol every 100 iterations, at 50%). The sixth stage went to
# level 0.9875 (2.5 N m) on one lucky training window and there finished 5% of its training
# stunts falling to 3% in 8M steps, while its sequence reward grew (15.7 to 18.9 per
# episode): turning over pays 5 per radian up to the last target (270 degrees), landing
# only the last key (5) and the success (10), so the run learned to turn and not to land.
base: backflip_stage6.yaml
task:
  rewards:
    stunt_success: 40                    # [-]
  curriculum:
    promote_at: 0.5                      # [-]
    eval_episodes: 60                    # [-]
    eval_every: 100                      # [-]
