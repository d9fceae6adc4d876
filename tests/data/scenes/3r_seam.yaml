# Planar 3R arm (T^3): every joint's goal is a short turn across +-pi.
name: 3r_seam
robot:
  urdf: ../../../robots/planar_3r.urdf
self_collision: {enabled: false}    # planar links share the z = 0 plane
obstacles:
  - {name: post, type: cylinder, radius: 0.2, length: 1.0, pose: {xyz: [0.0, 1.6, 0.0]}}
queries:
  - name: all_joints_across_pi
    start: [3.0, 3.0, 3.0]
    goal: [-3.0, -3.0, -3.0]
    expect: {solvable: true, max_length: 0.85}
planner: {name: RRTConnect, time: 2.0, seed: 2}
