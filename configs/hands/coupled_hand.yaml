# The project's own three-finger hand with coupled distal joints (scripts/make_coupled_hand.py),
# wrapped with the paper's actuator (RE 25 + 1:40) at every actuated joint: each finger's distal
# joint follows its proximal one, q_distal = 0.8 q_proximal (its URDF <mimic>), so one motor
# drives both (metric/spec.md section 8) and the hand has 6 actuated coordinates for 9 joints.
format: tvmmp-hand/1
urdf: coupled_hand.urdf
name: coupled_hand
mount: free
actuators:
  re25_g40: {file: ../actuators/re25_118752_g40.yaml, range: continuous}
joint_actuators: {"*": re25_g40}
fingers:
  - {name: f1, link: f1_distal, point: [0, 0, 0.06], radius: 0.009}
  - {name: f2, link: f2_distal, point: [0, 0, 0.06], radius: 0.009}
  - {name: f3, link: f3_distal, point: [0, 0, 0.06], radius: 0.009}
