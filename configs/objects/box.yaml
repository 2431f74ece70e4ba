# A box 0.10 x 0.06 x 0.04 m (meshes/box.obj). SI units.
format: tvmmp-object/1
mesh: ../../meshes/box.obj
density: 700.0                  # [kg/m^3], wood: 0.168 kg
friction: 0.5
scale: 1.0
