# Query 2 of 'table_objects': the straight joint-space line collides.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
    position: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: 1.25211, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: -0.515964, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: -1.54711, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -2.36329, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: 0.135715, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 2.69029, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: -1.904, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 1.0
