# Query 2 of 'bookshelf_thin': the straight joint-space line collides.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
    position: [0.951411, 0.0453725, -0.908342, -1.95159, 1.71751, 2.84279, 1.23736]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: 0.798834, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: 0.499177, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: -0.598948, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -2.42409, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: -2.65663, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 1.44336, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: 1.91356, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 1.0
