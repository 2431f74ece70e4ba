# The Barrett BH8-282 hand (Barrett Technology; URDF from dex-urdf, BSD-3-Clause:
# barrett_hand/LICENSE), free-mounted. Its URDF gives effort="0" (no actuator data): every joint
# here gets the finger motor's range through its worm drive (configs/actuators/barrett_bh8_*.yaml,
# with the published values cited there).
# Couplings: F1 and F2 spread "synchronously and symmetrically" (Barrett's BH8 system description),
# one motor: finger_2_prox_joint = -finger_1_prox_joint (metric/spec.md section 8). The spread is shared by
# two fingers, so the planner leaves it at the open pose and places the fingers by their own
# joints. The spread's gear ratio is not published: it gets the proximal drive's range (assumed).
# Each finger's two flexion joints are driven by one motor through Barrett's TorqueSwitch, a
# clutch: outside the rigid couplings of metric/spec.md section 8, so they stay independent here, each with
# the motor's full range (an upper bound on what the hand can do).
format: tvmmp-hand/1
urdf: barrett_hand/bhand_model.urdf
name: barrett_bh8
mount: free
actuators:
  bh8_proximal: {file: ../actuators/barrett_bh8_proximal.yaml, range: continuous}
  bh8_distal: {file: ../actuators/barrett_bh8_distal.yaml, range: continuous}
couplings:
  finger_2_prox_joint: {joint: finger_1_prox_joint, multiplier: -1}
joint_actuators:
  "finger_*_prox_joint": bh8_proximal
  "finger_*_med_joint": bh8_proximal
  "finger_*_dist_joint": bh8_distal
