# The paper's hand loaded from its URDF, with the RE 25 + 1:40 actuator at every joint (URDF
# has no actuator models). Loads to the same kinematics, masses and ranges as paper_hand.yaml.
format: tvmmp-hand/1
urdf: paper_hand.urdf
name: paper_hand_urdf
mount: fixed
actuators:
  re25_g40: {file: ../actuators/re25_118752_g40.yaml, range: continuous}
joint_actuators: {"*": re25_g40}
table_height: -0.005
open_pose: [0, 3.141592653589793, 0, 0,  0, 3.141592653589793, 0, 0,  0, 0, 0, 0,  0, 3.141592653589793, 0, 0]
fingers:
  - {name: f1, link: f1_link3, point: [0.1, 0, 0], radius: 0.005}
  - {name: f2, link: f2_link3, point: [0.1, 0, 0], radius: 0.005}
  - {name: f3, link: f3_link3, point: [0.1, 0, 0], radius: 0.005}
  - {name: f4, link: f4_link3, point: [0.1, 0, 0], radius: 0.005}
