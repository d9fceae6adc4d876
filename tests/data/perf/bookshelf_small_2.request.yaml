# Query 2 of 'bookshelf_small': the straight joint-space line collides.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
    position: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: 0.857557, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: 0.139021, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: -0.899936, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -2.1923, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: 1.23286, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 2.98863, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: 1.78486, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 1.0
