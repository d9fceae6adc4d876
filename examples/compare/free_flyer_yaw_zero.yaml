# SE(3): the free flyer (a 0.4 × 0.2 m body with a mast) flies 2 m through
# a 0.6 × 0.8 m window (y × z) while it yaws from 0.6 to -0.6 rad about z, 1.2 rad through
# 0. The naive twin stores the rotation as roll-pitch-yaw with yaw in
# [0, 2π) and interpolates it linearly: it yaws 5.1 rad the long way round.
# (There is no angle column in SE(3), so runs here never count as "long way";
# the path length shows it.) Quaternions are [x, y, z, w]: yaw 0.6 is
# [0, 0, sin 0.3, cos 0.3].
name: free_flyer_yaw_zero
robot:
  urdf: ../../robots/free_flyer.urdf
workspace: [[-2.0, -1.5, -0.5], [2.0, 1.5, 1.5]]
obstacles:
  - {name: left, type: box, size: [0.1, 1.2, 2.0], pose: {xyz: [0.0, -0.9, 0.5]}}
  - {name: right, type: box, size: [0.1, 1.2, 2.0], pose: {xyz: [0.0, 0.9, 0.5]}}
  - {name: top, type: box, size: [0.1, 0.6, 0.6], pose: {xyz: [0.0, 0.0, 1.2]}}
  - {name: bottom, type: box, size: [0.1, 0.6, 0.6], pose: {xyz: [0.0, 0.0, -0.2]}}
queries:
  - name: window_and_yaw_across_zero
    start: [-1.0, 0.0, 0.5, 0.0, 0.0, 0.29552021, 0.95533649]
    goal: [1.0, 0.0, 0.5, 0.0, 0.0, -0.29552021, 0.95533649]
    expect: {solvable: true}
planner: {name: RRTConnect, time: 2.0, seed: 1}
