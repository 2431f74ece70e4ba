format: tvmmp-object/1
mesh: ../../../meshes/box.obj
mass: 0.1
friction: 0.5
scale: 1e9
