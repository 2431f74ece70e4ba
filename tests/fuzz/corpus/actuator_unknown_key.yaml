# maxon RE 25, graphite brushes, 20 W, winding 118752 (24 V), with an ideal 1:40 gear: the
# paper's joint actuator (metric/spec.md section 3). Datasheet units as printed by maxon.
format: tvmmp-actuator/1
motor:
  name: maxon RE 25 118752
  no_load_speed_rpm: 9560
  nominal_torque_mNm: 26.3                   # max. continuous torque
  stall_torque_mNm: 243
  speed_torque_gradient_rpm_per_mNm: 40.3
  max_permissible_speed_rpm: 14000
colour: red
gear_ratio: 40
efficiency: 1.0
