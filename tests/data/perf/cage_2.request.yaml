# Query 2 of 'cage': the straight joint-space line collides.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
    position: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: 0.257874, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: 1.49341, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: -1.08318, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -0.973272, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: 2.60906, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 0.977819, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: -1.97543, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 1.0
