# Backflip, first attempt: fine-tuned from LargeHop's first stage (umv train --init-from
# policies/largehop/stage1, the one shipped with its checkpoint), which hops but has never
# turned over. configs/train.yaml's
# defaults (keys left out keep them) except:
# - the assist curriculum (curriculum.assist_torque_start, ours): a nose-up torque on the bike
#   frame while the rotation sequence is tracked, 80 N m at the start and none at level 1.
#   With both wheels down the weight holds the nose (about 100 N m lifts it); in the air
#   80 N m turns the robot (26 kg) over in about half a second.
# - the height curriculum from 0.6 of the guideline (LargeHop's 0.56 m rise is 0.6 of the
#   Backflip's 0.94 m), in steps of 0.05, the landing threshold and the margin widened by
#   half at the start;
# - the sequence reward weighted 5 per radian (a full turn pays 31, the line 35);
# - the action std kept at 0.3 or more.
task:
  rewards:
    sequence_orientation: 5              # [1/rad] -(change of theta)
  curriculum:
    height_start: 0.6                    # [-]
    height_step: 0.05                    # [-]
    margin_start: 1.5                    # [-]
    threshold_start: 1.5                 # [-]
    assist_torque_start: 80              # [N m]
ppo:
  learning_rate: 0.0003                  # [-]
  min_noise_std: 0.3                     # [-]
