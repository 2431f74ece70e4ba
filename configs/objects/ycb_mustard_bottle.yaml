# YCB 006_mustard_bottle (bottle), google_16k scan, 16380 triangles; extents 9.7 x 6.7 x 19.1 cm. SI units.
format: tvmmp-object/1
mesh: ../../meshes/ycb/mustard_bottle.obj
mass: 0.603                 # [kg], the YCB object list (Calli et al. 2015); 985 kg/m^3 over the mesh volume
friction: 0.5
scale: 1.0
