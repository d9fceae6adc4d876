# joint2 of the arm is limited to +-1.75 rad: a goal of 2.5 is refused.
name: bad_goal_out_of_limits
robot:
  urdf: ../../../robots/arm7.urdf
  srdf: ../../../robots/arm7.srdf
  group: arm
queries:
  - name: too_far
    start: ready
    goal: [0.0, 2.5, 0.0, -1.5, 0.0, 1.5, 0.0]
expect: {error: "'joint2' = 2.5 is outside"}
