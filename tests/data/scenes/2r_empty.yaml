# No obstacles at all: the geodesic is the answer.
name: 2r_empty
robot:
  urdf: ../../../robots/planar_2r.urdf
queries:
  - {name: free, start: [-2.0, 1.0], goal: [2.0, -1.0], expect: {solvable: true, max_length: 4.2832}}
planner: {name: RRT, time: 1.0, seed: 5}
