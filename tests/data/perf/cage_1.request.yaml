# Query 1 of 'cage': the straight joint-space line collides.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
    position: [1.34982, 1.51064, -1.59331, -2.14275, 2.13327, 2.69032, -0.322612]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: -1.21139, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: -0.181957, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: 2.37781, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -1.6956, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: -0.367257, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 2.93034, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: 0.276447, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 1.0
