# Planar 2R arm (T²) among three posts. Both joints cross 0 the short way,
# (0.5, 0.7) to (-0.5, -0.7): 2.4 rad of joint travel in one free edge. The
# naive twin reads the goal as (5.78, 5.58), sweeps both joints the long way
# round, and has to weave between the posts' C-obstacle bands to do it.
name: 2r_posts_long_way
robot:
  urdf: ../../robots/planar_2r.urdf
obstacles:
  - {name: post_a, type: cylinder, radius: 0.15, length: 1.0, pose: {xyz: [-1.25, 0.25, 0.0]}}
  - {name: post_b, type: cylinder, radius: 0.15, length: 1.0, pose: {xyz: [-0.5, 1.25, 0.0]}}
  - {name: post_c, type: cylinder, radius: 0.15, length: 1.0, pose: {xyz: [0.25, -1.5, 0.0]}}
queries:
  - name: both_joints_across_zero
    start: [0.5, 0.7]
    goal: [-0.5, -0.7]
    expect: {solvable: true, max_length: 2.4001}
planner: {name: RRTConnect, time: 2.0, seed: 1}
