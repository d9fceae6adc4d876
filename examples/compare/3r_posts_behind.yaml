# Planar 3R arm (T³): all three joints cross 0 the short way, 0.5 rad each
# side of it. Three posts stand where the naive twin's long way round sweeps
# the links, so it cannot turn all joints at once and must fold past them.
name: 3r_posts_behind
robot:
  urdf: ../../robots/planar_3r.urdf
self_collision: {enabled: false}    # planar links share the z = 0 plane
obstacles:
  - {name: post_a, type: cylinder, radius: 0.2, length: 1.0, pose: {xyz: [-1.0, 0.75, 0.0]}}
  - {name: post_b, type: cylinder, radius: 0.2, length: 1.0, pose: {xyz: [-0.75, -1.0, 0.0]}}
  - {name: post_c, type: cylinder, radius: 0.2, length: 1.0, pose: {xyz: [0.5, 1.5, 0.0]}}
queries:
  - name: all_joints_across_zero
    start: [0.5, 0.5, 0.5]
    goal: [-0.5, -0.5, -0.5]
    expect: {solvable: true, max_length: 3.0001}
planner: {name: RRTConnect, time: 2.0, seed: 1}
