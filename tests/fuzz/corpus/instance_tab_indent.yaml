# Planar two-finger grasp: two 2R fingers (links 0.1 m and 0.08 m, bases at (-0.15, -0.1) and
# (0.15, -0.1), elbows out) hold a disc of radius 0.1 m by their tips,
# F-points with mu 0.5, RE 25 + 1:40 joints, the disc's weight of 1 N as the REFS.
# RVDS: up, up-left, up-right and a turn.  Run:  tvmmp measure configs/instances/planar_two_finger.yaml
format: tvmmp-instance/1
dimension: 2
object_origin: [0.0, 0.02]
operating_ranges:
  re25_g40:
    vertices: [[0, 0], [1.052, 0], [1.052, 22.25], [0, 25.03]]
joints:
  - {name: left_1, range: re25_g40}
  - {name: left_2, range: re25_g40}
  - {name: right_1, range: re25_g40}
  - {name: right_2, range: re25_g40}
contacts:
  - name: left_tip
    state: F
	mu: 0.5
    position: [-0.1, 0.02]
    normal: [1.0, 0.0]
    jacobian: [[-0.12, -0.023561855634, 0, 0], [0.05, 0.076451546479, 0, 0]]
  - name: right_tip
    state: F
	mu: 0.5
    position: [0.1, 0.02]
    normal: [-1.0, 0.0]
    jacobian: [[0, 0, -0.12, -0.023561855634], [0, 0, -0.05, -0.076451546479]]
refs:
  - [0, -1.0, 0]
rvds:
  - [0, 1, 0]
  - [-1, 1, 0]
  - [1, 1, 0]
  - [0, 0, 1]
  - [0, 0, 0]
