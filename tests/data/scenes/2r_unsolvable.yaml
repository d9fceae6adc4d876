# Two posts at radius 0.5 on the y axis stop link 1 at theta1 = +-pi/2, so the
# free space splits in two: the arm cannot turn from facing +x to facing -x.
name: 2r_unsolvable
robot:
  urdf: ../../../robots/planar_2r.urdf
obstacles:
  - {name: post_up, type: cylinder, radius: 0.1, length: 1.0, pose: {xyz: [0.0, 0.5, 0.0]}}
  - {name: post_down, type: cylinder, radius: 0.1, length: 1.0, pose: {xyz: [0.0, -0.5, 0.0]}}
queries:
  - name: other_component
    start: [0.0, 0.5]
    goal: [3.14159, 0.5]
expect: {solvable: false}
planner: {name: RRTConnect, time: 0.5, seed: 4}
