format: tvmmp-task/1
name: bad
refs: {weight: true}
rvds: [[0, 0, 1, 0, 0, 0]]
contacts: {fingers: [f1, S]}
