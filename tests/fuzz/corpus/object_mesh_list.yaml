format: tvmmp-object/1
mesh: [a, b]
mass: 0.1
friction: 0.5
