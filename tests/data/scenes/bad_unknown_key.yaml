# A typo in a key must give a clear error with a "did you mean".
name: bad_unknown_key
robot:
  urdf: ../../../robots/planar_2r.urdf
obstacels:
  - {name: post, type: sphere, radius: 0.1}
queries:
  - {start: [0, 0], goal: [1, 1]}
expect: {error: "did you mean 'obstacles'"}
