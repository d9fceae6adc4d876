# Two alternative goals: the hand inside the crate (no collision-free IK solution)
# and table.request.yaml's joint goal; meeting either solves the request.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7, finger_joint1, finger_joint2]
    position: [0.199, -0.064, 0.21, -1.955, 0.014, 1.893, 0.784, 0.0, 0.0]
goal_constraints:
  - position_constraints:
      - header: {frame_id: world}
        link_name: hand
        constraint_region:
          primitives: [{type: 3, dimensions: [0.02, 0.01]}]
          primitive_poses: [{position: [0.5, 0.0, 0.38], orientation: [0, 0, 0, 1]}]
  - joint_constraints:
      - {joint_name: joint1, position: -0.197, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint2, position: -0.063, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint3, position: -0.212, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint4, position: -1.955, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint5, position: -0.014, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint6, position: 1.893, tolerance_above: 0.001, tolerance_below: 0.001}
      - {joint_name: joint7, position: 0.784, tolerance_above: 0.001, tolerance_below: 0.001}
group_name: arm
allowed_planning_time: 5.0
