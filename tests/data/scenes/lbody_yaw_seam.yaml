# SE(2): a short turn of the L-body across yaw = +-pi while it moves 1 m.
name: lbody_yaw_seam
robot:
  urdf: ../../../robots/se2_lbody.urdf
  rot_weight: 0.5
workspace: [[-2.0, -2.0, -1.0], [2.0, 2.0, 1.0]]
obstacles:
  - {name: pillar, type: cylinder, radius: 0.2, length: 1.0, pose: {xyz: [0.0, 1.5, 0.0]}}
queries:
  - name: turn_across_pi
    start: [-0.5, 0.0, 3.0]
    goal: [0.5, 0.0, -3.0]
    expect: {solvable: true, max_length: 1.1416}    # 1.0 + 0.5 * (2 pi - 6)
planner: {name: RRTConnect, time: 2.0, seed: 2}
