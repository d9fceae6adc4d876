# The arm7_table problem with pose goals: the hand over the crate (FK of the
# joint goal of arm7_table.yaml), given in the world and, in the second query,
# relative to link0 with per-axis orientation tolerances; the third query has
# two alternatives, one of them a hand pose inside the crate (no valid IK
# solution), so the configuration must be the one reached; the fourth keeps the
# hand pointing down along the whole path (a path constraint, free about z).
name: arm7_pose_goal
robot:
  urdf: ../../../robots/arm7.urdf
  srdf: ../../../robots/arm7.srdf
  group: arm
  fixed: {finger_joint1: 0.02}
obstacles:
  - {name: table, type: box, size: [0.8, 1.2, 0.04], pose: {xyz: [0.65, 0.0, 0.2]}}
  - {name: crate, type: box, size: [0.15, 0.3, 0.3], pose: {xyz: [0.5, 0.0, 0.37]}}
  - {name: bottle, type: cylinder, radius: 0.04, length: 0.3, pose: {xyz: [0.45, 0.3, 0.37]}}
  - {name: ball, type: sphere, radius: 0.06, pose: {xyz: [0.45, -0.3, 0.28], quat: [0, 0, 0, 1]}}
queries:
  - name: hand_over_the_crate
    start: ready
    goal:
      link: hand
      position: [0.681, -0.0923, 0.4403]
      orientation: [-0.1545, -0.8387, -0.3551, 0.3829]
      tolerance: {position: 0.001, orientation: 0.01}
    expect: {solvable: true}
  - name: in_link0_per_axis
    start: ready
    goal:
      link: hand
      frame: link0
      position: [0.681, -0.0923, 0.4403]
      orientation: [-0.1545, -0.8387, -0.3551, 0.3829]
      tolerance: {position: 0.002, orientation: [0.01, 0.01, 0.05]}
    expect: {solvable: true}
  - name: alternatives
    start: ready
    goal:
      any:
        - {link: hand, position: [0.5, 0.0, 0.37], orientation: [1, 0, 0, 0]}
        - {joint1: -0.74, joint2: 1.125, joint3: 1.206, joint4: -0.814, joint5: 0.035, joint6: 0.984, joint7: -2.395}
    expect: {solvable: true}
  - name: level_hand
    start: ready
    goal:
      link: hand
      position: [0.3, -0.35, 0.593]
      orientation: [1, 0, 0, 0]
      tolerance: {position: 0.001, orientation: [0.01, 0.01, 3.1416]}
    path_constraint:
      link: hand
      orientation: [1, 0, 0, 0]
      tolerance: {orientation: [0.03, 0.03, 3.1416]}
    expect: {solvable: true}
planner: {name: RRTConnect, time: 5.0, seed: 5}
