# Query 2 of 'box': the straight joint-space line collides.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
    position: [0.709825, 0.0971153, 0.195182, -1.88831, 2.79894, 1.894, 2.35571]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: 0.831802, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: 0.533735, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: -0.737353, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -2.16562, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: 0.170076, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 2.39944, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: -1.55269, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 1.0
