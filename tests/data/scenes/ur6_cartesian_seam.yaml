# The UR-style arm turns its tool 0.6 rad about the tool's z axis, which is wrist_3's
# axis: on ur6_continuous wrist_3 crosses the ±π seam (2.9 -> -2.78, a short arc);
# on ur6 the same turn from 5.9 rad runs into wrist_3's +2π limit.
name: ur6_cartesian_seam
robot:
  urdf: ../../../robots/ur6_continuous.urdf
cartesian:
  - name: across_the_seam
    link: tool0
    start: [0.3, -1.2, 1.5, -1.9, -1.57, 2.9]
    delta: [0, 0, 0]
    rpy: [0, 0, 0.6]
    jump_threshold: 3.0
    revolute_jump_threshold: 0.1
    expect: {fraction: 1.0}
  - name: up_along_the_tool
    link: tool0
    start: [0.3, -1.2, 1.5, -1.9, -1.57, 2.9]
    delta: [0, 0, 0.1]
    expect: {fraction: 1.0}
