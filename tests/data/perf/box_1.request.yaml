# Query 1 of 'box': the straight joint-space line collides.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
    position: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: -0.369657, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: 0.488772, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: 0.228671, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -2.1526, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: -0.920523, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 2.51471, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: 0.33654, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 1.0
