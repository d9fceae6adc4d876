# Narrow passage: link 2 must swing through a 0.44 m slot between two posts
# (the capsule is 0.10 m wide).
name: 2r_narrow
robot:
  urdf: ../../../robots/planar_2r.urdf
obstacles:
  - {name: post_a, type: cylinder, radius: 0.25, length: 1.0, pose: {xyz: [1.4, 0.47, 0.0]}}
  - {name: post_b, type: cylinder, radius: 0.25, length: 1.0, pose: {xyz: [1.4, -0.47, 0.0]}}
  - {name: wall_up, type: box, size: [0.1, 1.2, 1.0], pose: {xyz: [1.45, 1.2, 0.0]}}
  - {name: wall_down, type: box, size: [0.1, 1.2, 1.0], pose: {xyz: [1.45, -1.2, 0.0]}}
queries:
  - name: through_the_slot
    start: [0.0, 2.2]
    goal: [0.0, 0.0]
    expect: {solvable: true}
planner: {name: RRTConnect, time: 3.0, seed: 3}
