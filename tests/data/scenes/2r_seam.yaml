# The planar 2R arm crosses the seam of its torus: the short way from
# theta1 = 0.1 to theta1 = 2*pi - 0.1 passes through 0, 0.2 rad in all.
name: 2r_seam
robot:
  urdf: ../../../robots/planar_2r.urdf
obstacles:
  - name: post
    type: cylinder
    radius: 0.15
    length: 1.0
    pose: {xyz: [-1.2, -1.2, 0.0]}
queries:
  - name: across_seam
    start: [0.1, 0.0]
    goal: [6.183185307179586, 0.0]     # given in [0, 2*pi): the same as -0.1
    expect: {solvable: true, max_length: 0.2001}
  - name: elbow_across_pi
    start: {joint1: 1.0, joint2: 3.0}
    goal: {joint1: 1.0, joint2: -3.0}
    expect: {solvable: true, max_length: 0.2832}
planner: {name: RRTConnect, time: 2.0, seed: 1}
