# YCB 013_apple (near-sphere), google_16k scan, 16384 triangles; extents 7.5 x 7.5 x 7.2 cm. SI units.
format: tvmmp-object/1
mesh: ../../meshes/ycb/apple.obj
mass: 0.068                 # [kg], the YCB object list (Calli et al. 2015); 276 kg/m^3 over the mesh volume
friction: 0.5
scale: 1.0
