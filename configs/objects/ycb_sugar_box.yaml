# YCB 004_sugar_box (box), google_16k scan, 16384 triangles; extents 4.9 x 9.4 x 17.6 cm. SI units.
format: tvmmp-object/1
mesh: ../../meshes/ycb/sugar_box.obj
mass: 0.514                 # [kg], the YCB object list (Calli et al. 2015); 806 kg/m^3 over the mesh volume
friction: 0.5
scale: 1.0
