# Query 1 of 'under_table': the straight joint-space line collides.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
    position: [-1.99391, -1.59616, 2.0847, -2.30958, 1.98811, 2.99698, 1.72774]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: 1.4559, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: 0.0206622, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: -1.84229, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -1.55072, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: 1.56859, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 1.62947, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: 1.07862, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 1.0
