# Query 2 of 'bookshelf_small': the straight joint-space line collides.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
    position: [1.87989, 0.523331, -1.70764, -2.14903, 2.1671, 2.41877, 0.0252194]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: 1.50251, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: -1.66468, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: -1.82143, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -2.21421, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: 2.25372, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 2.56343, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: -1.83922, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 1.0
