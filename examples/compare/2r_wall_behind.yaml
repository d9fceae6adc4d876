# Planar 2R arm (T²) with a post close behind its base. The shoulder turns
# from 0.45 to -0.45 rad: 0.9 rad through 0 the short way. In the naive
# chart [0, 2π) the same goal reads 5.83, and the only straight-line way from
# 0.45 to 5.83 sweeps the shoulder through π, where link 1 hits the post:
# the naive twin cannot solve a problem the torus planner solves in one edge.
name: 2r_wall_behind
robot:
  urdf: ../../robots/planar_2r.urdf
obstacles:
  - {name: post_behind, type: cylinder, radius: 0.15, length: 1.0, pose: {xyz: [-0.6, 0.0, 0.0]}}
  - {name: post_far, type: cylinder, radius: 0.2, length: 1.0, pose: {xyz: [0.3, 1.7, 0.0]}}
queries:
  - name: shoulder_across_zero
    start: [0.45, 1.2]
    goal: [-0.45, 1.2]
    expect: {solvable: true, max_length: 0.9001}
planner: {name: RRTConnect, time: 2.0, seed: 1}
