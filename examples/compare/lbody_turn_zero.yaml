# SE(2): the L-shaped body slides 1.2 m between two pillars while its yaw
# turns from 0.7 to -0.7 rad through 0. The naive twin's yaw lives in
# [0, 2π), so it turns the body 4.9 rad the other way round, which the
# pillars leave room for only in the open ends of the room.
name: lbody_turn_zero
robot:
  urdf: ../../robots/se2_lbody.urdf
  rot_weight: 0.5
workspace: [[-2.0, -2.0, -1.0], [2.0, 2.0, 1.0]]
obstacles:
  - {name: pillar_top, type: cylinder, radius: 0.25, length: 1.0, pose: {xyz: [0.0, 1.45, 0.0]}}
  - {name: pillar_bottom, type: cylinder, radius: 0.25, length: 1.0, pose: {xyz: [0.0, -1.05, 0.0]}}
queries:
  - name: slide_and_turn_across_zero
    start: [-0.6, -0.1, 0.7]
    goal: [0.6, -0.1, -0.7]
    expect: {solvable: true}
planner: {name: RRTConnect, time: 2.0, seed: 1}
