# A cylinder, radius 0.04 m, height 0.12 m, axis z (meshes/cylinder.obj). SI units.
format: tvmmp-object/1
mesh: ../../meshes/cylinder.obj
density: 1000.0                 # [kg/m^3], a full can of water: about 0.60 kg
friction: 0.4
scale: 1.0
