# YCB 011_banana (long, curved), google_16k scan, 16384 triangles; extents 10.9 x 17.8 x 3.7 cm. SI units.
format: tvmmp-object/1
mesh: ../../meshes/ycb/banana.obj
mass: 0.066                 # [kg], the YCB object list (Calli et al. 2015); 385 kg/m^3 over the mesh volume
friction: 0.5
scale: 1.0
