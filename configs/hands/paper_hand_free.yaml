# The paper's hand from its URDF, free-mounted (the planner chooses the wrist pose), with the
# RE 25 + 1:40 actuator at every joint: paper_hand_urdf.yaml's kinematics, masses and ranges
# without the fixed base. For objects that do not sit at the fixed hand's workspace centre.
format: tvmmp-hand/1
urdf: paper_hand.urdf
name: paper_hand_free
mount: free
actuators:
  re25_g40: {file: ../actuators/re25_118752_g40.yaml, range: continuous}
joint_actuators: {"*": re25_g40}
open_pose: [0, 3.141592653589793, 0, 0,  0, 3.141592653589793, 0, 0,  0, 0, 0, 0,  0, 3.141592653589793, 0, 0]
fingers:
  - {name: f1, link: f1_link3, point: [0.1, 0, 0], radius: 0.005}
  - {name: f2, link: f2_link3, point: [0.1, 0, 0], radius: 0.005}
  - {name: f3, link: f3_link3, point: [0.1, 0, 0], radius: 0.005}
  - {name: f4, link: f4_link3, point: [0.1, 0, 0], radius: 0.005}
