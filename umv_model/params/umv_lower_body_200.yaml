# An experiment, not the UMV: umv_model/params/umv.yaml with the lower-body (boing) joint's
# motor torque limit raised from 150 to 200 N m. At the Backflip's push-off that joint turns
# well under its speed limit, so its torque is what binds (inferred from recordings, which
# hold no torques); policies/unfinished/backflip/lower_body_200/ was trained and evaluated
# with this file (umv train / umv eval --params umv_model/params/umv_lower_body_200.yaml).
# Keys left out keep umv.yaml's defaults.
actuators:
  lower_body:
    torque_limit: 200                    # [N m] lower-body joint: motor torque limit
