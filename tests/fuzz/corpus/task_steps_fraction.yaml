format: tvmmp-task/1
name: bad
refs: {weight: true}
rvds: [[0, 0, 1, 0, 0, 0]]
trajectory: {translation: [0, 0, 0.05], steps: 2.5}
