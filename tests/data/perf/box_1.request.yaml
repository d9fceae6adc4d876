# Query 1 of 'box': the straight joint-space line collides.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
    position: [0.128321, 0.855022, -0.105481, -1.50698, 0.0855586, 1.05022, 1.38626]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: 1.03633, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: 1.37957, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: 1.32072, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -0.133646, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: -1.75768, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 0.298324, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: -0.351537, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 1.0
