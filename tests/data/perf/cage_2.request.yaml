# Query 2 of 'cage': the straight joint-space line collides.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
    position: [0.684144, 1.30102, 1.7173, -0.491288, 1.37518, 1.94961, 1.78948]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: -0.198118, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: 0.160646, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: 0.187732, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -2.30318, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: -0.539509, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 2.73412, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: 1.11194, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 1.0
