# SE(2) x S1 x I3: the base drives around a crate while the base yaw and the
# continuous wrist both turn the short way across +-pi.
name: mobile_manipulator_crates
robot:
  urdf: ../../../robots/mobile_manipulator.urdf
workspace: [[-3.0, -3.0, 0.0], [3.0, 3.0, 2.0]]
obstacles:
  - {name: crate_a, type: box, size: [0.6, 0.6, 0.8], pose: {xyz: [1.2, 0.0, 0.4]}}
  - {name: crate_b, type: box, size: [0.6, 0.6, 0.8], pose: {xyz: [-1.2, 0.3, 0.4]}}
  - {name: shelf, type: box, size: [1.6, 0.3, 1.2], pose: {xyz: [0.0, -1.6, 0.6]}}
queries:
  - name: around_crate_a
    start: {base: [0.3, 0.1, 2.9], shoulder_yaw: 0.4, shoulder_pitch: 0.3, elbow: -0.6, wrist: 3.0}
    goal: {base: [2.1, 0.1, -2.9], shoulder_yaw: -0.4, shoulder_pitch: 0.2, elbow: -0.8, wrist: -3.0}
    expect: {solvable: true}
planner: {name: RRTConnect, time: 5.0, seed: 4}
