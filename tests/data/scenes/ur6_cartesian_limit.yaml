# The tool turn of ur6_cartesian_seam on ur6, whose wrist_3 is revolute with limits
# ±2π: from 5.9 rad it stops at the limit, 0.383 of 0.6 rad into the turn.
name: ur6_cartesian_limit
robot:
  urdf: ../../../robots/ur6.urdf
cartesian:
  - name: into_the_wrist_limit
    link: tool0
    start: [0.3, -1.2, 1.5, -1.9, -1.57, 5.9]
    delta: [0, 0, 0]
    rpy: [0, 0, 0.6]
    expect: {fraction: 0.64, stop_reason: joint_limit}
