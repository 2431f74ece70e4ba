format: tvmmp-task/1
name: bad
refs: {weight: maybe}
rvds: [[0, 0, 1, 0, 0, 0]]
