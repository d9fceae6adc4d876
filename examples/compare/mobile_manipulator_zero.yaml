# SE(2) × S¹ × I³: the mobile manipulator drives 2.4 m through a corridor of
# low walls (0.3 m high, 0.7 m apart) while its base yaw (0.4 to -0.4) and
# its continuous wrist (1.0 to -1.0) both turn through 0. The naive twin
# turns both the long way round. The base cannot turn in place inside the
# corridor (its half-diagonal, 0.36 m, exceeds the corridor's half-width,
# 0.35 m), so it has to make its half turn in the open before or after it.
name: mobile_manipulator_zero
robot:
  urdf: ../../robots/mobile_manipulator.urdf
workspace: [[-2.5, -2.0, 0.0], [2.5, 2.0, 2.0]]
obstacles:
  - {name: wall_left, type: box, size: [1.4, 0.1, 0.3], pose: {xyz: [0.0, 0.4, 0.15]}}
  - {name: wall_right, type: box, size: [1.4, 0.1, 0.3], pose: {xyz: [0.0, -0.4, 0.15]}}
  - {name: shelf, type: box, size: [1.2, 0.3, 1.2], pose: {xyz: [0.0, 1.4, 0.6]}}
queries:
  - name: corridor_and_turn_across_zero
    start: {base: [-1.2, 0.0, 0.4], shoulder_yaw: 0.3, shoulder_pitch: 0.2, elbow: -0.5, wrist: 1.0}
    goal: {base: [1.2, 0.0, -0.4], shoulder_yaw: -0.3, shoulder_pitch: 0.2, elbow: -0.5, wrist: -1.0}
    expect: {solvable: true}
planner: {name: RRTConnect, time: 2.0, seed: 1}
