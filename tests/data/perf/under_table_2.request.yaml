# Query 2 of 'under_table': the straight joint-space line collides.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
    position: [1.79118, -0.308621, -2.23895, -1.47202, 1.75231, 0.514545, -2.64542]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: 1.38134, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: -1.40054, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: -2.13458, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -2.46459, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: 1.63834, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 1.76975, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: -1.52576, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 1.0
