# SE(2): the L-shaped body crosses a wall through a 0.7 m gap. Across, it is
# 1.0 m tall and 0.6 m wide, so it has to turn to get through.
name: lbody_gap
robot:
  urdf: ../../../robots/se2_lbody.urdf
workspace: [[-2.5, -2.0, -1.0], [2.5, 2.0, 1.0]]
obstacles:
  - {name: wall_top, type: box, size: [0.2, 1.65, 0.4], pose: {xyz: [0.0, 1.175, 0.0]}}
  - {name: wall_bottom, type: box, size: [0.2, 1.65, 0.4], pose: {xyz: [0.0, -1.175, 0.0]}}
queries:
  - name: through_the_gap
    start: {base: [-1.5, -0.5, 0.0]}
    goal: {base: [1.5, -0.5, 0.0]}
    expect: {solvable: true}
planner: {name: RRTConnect, time: 3.0, seed: 1}
