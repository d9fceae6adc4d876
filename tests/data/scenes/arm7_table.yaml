# The 7-DoF arm (primitive links) starts at the SRDF's "ready" pose and reaches
# over a box standing on a table. Start and goal are given in two forms: a
# group-state name and a joint mapping.
name: arm7_table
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
  - name: over_the_crate
    start: ready
    goal: {joint1: -0.74, joint2: 1.125, joint3: 1.206, joint4: -0.814, joint5: 0.035, joint6: 0.984, joint7: -2.395}
    expect: {solvable: true}
planner: {name: RRTConnect, time: 5.0, seed: 5}
