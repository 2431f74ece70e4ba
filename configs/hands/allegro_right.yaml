# The right Allegro hand (SimLab, BSD-2-Clause: allegro_hand/LICENSE), free-mounted: the planner
# chooses the wrist (base_link) pose. Its URDF names no actuators, so every joint gets the box
# range of its URDF effort and velocity limits (10 N m, 3.14 rad/s), and the tools say so.
format: tvmmp-hand/1
urdf: allegro_hand/allegro_hand_right.urdf
name: allegro_right
mount: free
fingers:                       # tips: the centre of each rounded fingertip (its collision mesh is a
                               # cap of radius 0.012 m there, ending at the tip link's origin)
  - {name: index, link: link_3.0_tip, point: [0, 0, -0.012], radius: 0.012}
  - {name: middle, link: link_7.0_tip, point: [0, 0, -0.012], radius: 0.012}
  - {name: ring, link: link_11.0_tip, point: [0, 0, -0.012], radius: 0.012}
  - {name: thumb, link: link_15.0_tip, point: [0, 0, -0.012], radius: 0.012}
