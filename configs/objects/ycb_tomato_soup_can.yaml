# YCB 005_tomato_soup_can (cylinder), google_16k scan, 16380 triangles; extents 6.8 x 6.8 x 10.2 cm. SI units.
format: tvmmp-object/1
mesh: ../../meshes/ycb/tomato_soup_can.obj
mass: 0.349                 # [kg], the YCB object list (Calli et al. 2015); 1093 kg/m^3 over the mesh volume
friction: 0.5
scale: 1.0
