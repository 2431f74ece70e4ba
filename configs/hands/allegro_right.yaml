# The right Allegro hand (SimLab, BSD-2-Clause: allegro_hand/LICENSE), free-mounted: the planner
# chooses the wrist (base_link) pose. Its URDF names no actuators, so every joint gets the box
# range of its URDF effort and velocity limits (10 N m, 3.14 rad/s), and the tools say so.
format: tvmmp-hand/1
urdf: allegro_hand/allegro_hand_right.urdf
name: allegro_right
mount: free
fingers:                       # tips: the fingertip links' origins (the end of each finger)
  - {name: index, link: link_3.0_tip}
  - {name: middle, link: link_7.0_tip}
  - {name: ring, link: link_11.0_tip}
  - {name: thumb, link: link_15.0_tip}
