# Query 1 of 'table_objects': the straight joint-space line collides.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
    position: [0.360435, 0.181593, 0.311206, -1.97393, -1.62764, 2.11449, -2.33268]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: -1.54473, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: 0.396998, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: 1.10469, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -2.00473, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: 1.42295, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 2.57336, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: -0.986169, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 1.0
