# Planar 2R arm (T²): the elbow swings from 0.6 to -0.6 rad through the
# straight-arm pose while the shoulder barely moves. The naive twin reads
# the goal elbow angle as 5.68 and swings link 2 all the way round through
# the folded pose, past two posts close to the base.
name: 2r_elbow_fold
robot:
  urdf: ../../robots/planar_2r.urdf
obstacles:
  - {name: post_left, type: cylinder, radius: 0.15, length: 1.0, pose: {xyz: [0.2, 0.75, 0.0]}}
  - {name: post_right, type: cylinder, radius: 0.15, length: 1.0, pose: {xyz: [0.75, -0.8, 0.0]}}
  - {name: post_out, type: cylinder, radius: 0.2, length: 1.0, pose: {xyz: [2.0, 1.4, 0.0]}}
queries:
  - name: elbow_across_zero
    start: [2.0, 0.6]
    goal: [1.9, -0.6]
    expect: {solvable: true, max_length: 1.3001}
planner: {name: RRTConnect, time: 2.0, seed: 1}
