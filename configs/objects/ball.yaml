# The paper's object (metric/spec.md section 7): a ball of radius 0.1 m. SI units.
format: tvmmp-object/1
mesh: ../../meshes/ball.obj     # relative to this file
mass: 0.1019                    # [kg]: weight 1 N (mg = 1 N, the paper's Case 1 and 2)
friction: 0.3                   # mu against the fingers (the paper's)
scale: 1.0
