# Straight-line moves of the 7-DoF arm's hand from "ready" (hand at x 0.31, z 0.59,
# pointing down) over a table whose top is at z = 0.30: one followed to the end, and
# one stop of each kind the tracker reports.
name: arm7_cartesian
robot:
  urdf: ../../../robots/arm7.urdf
  srdf: ../../../robots/arm7.srdf
  group: arm
  fixed: {finger_joint1: 0.02}
obstacles:
  - {name: table, type: box, size: [0.4, 0.8, 0.1], pose: {xyz: [0.45, 0.0, 0.25]}}
cartesian:
  - name: lift
    link: hand
    start: ready
    delta: [0, 0, 0.1]
    frame: root
    max_step: 0.005
    expect: {fraction: 1.0, stop_reason: null}
  - name: approach_then_lift               # absolute waypoints, the orientation kept
    link: hand
    start: ready
    waypoints:
      - {xyz: [0.40, 0.0, 0.50]}
      - {xyz: [0.40, 0.10, 0.50], quat: [0.9238795, -0.3826834, 0, 0]}
      - {delta: [0, 0, -0.05], frame: tool}
    expect: {fraction: 1.0}
  - name: into_the_table                   # stops above the table top
    link: hand
    start: ready
    delta: [0, 0, -0.35]
    frame: root
    expect: {fraction: 0.5, stop_reason: collision}
  - name: out_of_reach
    link: hand
    start: ready
    delta: [1.0, 0, 0]
    frame: root
    expect: {fraction: 0.41, stop_reason: ik}
  - name: back_to_the_shoulder_limit       # joint2 reaches -1.75
    link: hand
    start: ready
    delta: [-0.6, 0, 0]
    frame: root
    expect: {fraction: 0.59, stop_reason: joint_limit}
