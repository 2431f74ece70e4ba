format: tvmmp-object/1
mesh: ../../../meshes/box.obj
mass: 1e308
friction: 0.5
