# Lift the object 0.05 m straight up from the table (in 10 steps), keeping it movable upwards
# and sideways (the paper's RVDS pyramid, Sec. V) while it holds its weight. SI units.
format: tvmmp-task/1
name: lift
object: {xy: [-0.025, 0], yaw: 0}   # resting on the table; between the paper hand's finger bases
refs: {weight: true}                 # REFS: the weight (0, 0, -m g, 0, 0, 0)
rvds:                                # object twists [v; w] to keep generable
  - [1, 1, 1, 0, 0, 0]
  - [1, -1, 1, 0, 0, 0]
  - [-1, 1, 1, 0, 0, 0]
  - [-1, -1, 1, 0, 0, 0]
trajectory: {translation: [0, 0, 0.05], rotation_z: 0, steps: 10}
contacts: {default: F}               # every fingertip a static-friction point (F); N per finger possible
table_contact: true                  # D-points where the object rests on the table, at the start only
friction_cone_sides: 8
