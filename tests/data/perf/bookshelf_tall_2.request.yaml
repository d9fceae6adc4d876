# Query 2 of 'bookshelf_tall': the straight joint-space line collides.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
    position: [-1.02854, -0.156559, 0.615169, -1.60715, 1.35643, 1.36328, -0.0230139]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: 1.56626, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: 0.0736428, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: -1.62097, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -2.31512, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: 2.43361, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 1.954, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: -1.8028, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 1.0
