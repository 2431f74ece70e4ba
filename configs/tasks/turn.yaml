# Raise the object 0.02 m and turn it 0.5 rad about the vertical axis through its origin (in 10
# steps), keeping it turnable both ways and liftable.
format: tvmmp-task/1
name: turn
object: {xy: [-0.025, 0], yaw: 0}
refs: {weight: true}
rvds:
  - [0, 0, 0, 0, 0, 1]
  - [0, 0, 0, 0, 0, -1]
  - [0, 0, 1, 0, 0, 0]
trajectory: {translation: [0, 0, 0.02], rotation_z: 0.5, steps: 10}
contacts: {default: F}
table_contact: true
friction_cone_sides: 8
