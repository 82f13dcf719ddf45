# The WASABI-style baselines of reports/ (umv train --baseline wasabi --interval S --config
# configs/wasabi_baseline.yaml): configs/train.yaml's driving recipe, with one change. A due
# stunt starts after 3 s of waiting for the trigger gate, open or not: trained under the
# recipe's gate alone, the baseline learned not to follow the approach command, which held
# its failing stunts off (5 stunts in 100 evaluation episodes, docs/training.md).
base: train.yaml
task:
  episode:
    trigger_max_wait_s: 3
