# Hold the object against its weight plus 0.5 N disturbances in every direction, keeping it
# movable in every translational direction, with the table taking no load (the grasp alone
# holds it, as just after a lift: with the table's D-points it could not move down). No motion.
format: tvmmp-task/1
name: hold
object: {xy: [-0.025, 0], yaw: 0}
refs:
  weight: true
  disturbances:                      # REFS = {weight + d}: [f; m] about the object origin [N, N m]
    - [0.5, 0, 0, 0, 0, 0]
    - [-0.5, 0, 0, 0, 0, 0]
    - [0, 0.5, 0, 0, 0, 0]
    - [0, -0.5, 0, 0, 0, 0]
    - [0, 0, 0.5, 0, 0, 0]
    - [0, 0, -0.5, 0, 0, 0]
rvds:
  - [1, 0, 0, 0, 0, 0]
  - [-1, 0, 0, 0, 0, 0]
  - [0, 1, 0, 0, 0, 0]
  - [0, -1, 0, 0, 0, 0]
  - [0, 0, 1, 0, 0, 0]
  - [0, 0, -1, 0, 0, 0]
trajectory: {steps: 0}
contacts: {default: F}
table_contact: false                 # held in the air: no D-points with the table
friction_cone_sides: 8
