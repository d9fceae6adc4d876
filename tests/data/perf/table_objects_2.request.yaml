# Query 2 of 'table_objects': the straight joint-space line collides.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
    position: [-1.68242, 0.833125, 1.32275, -1.8224, 1.13484, 2.04993, -1.49316]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: 0.47435, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: 1.11362, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: 0.589843, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -0.691092, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: -1.78427, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 0.430321, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: -0.472726, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 1.0
