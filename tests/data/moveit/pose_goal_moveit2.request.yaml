# table.request.yaml's goal as a pose: the hand within a 2 mm box around the pose the
# joint goal gives, turned as there (MoveIt 2: parameterization 1 = rotation vector),
# in the world frame. Vectors as {x, y, z} mappings, as MoveIt's own dumps write them.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7, finger_joint1, finger_joint2]
    position: [0.199, -0.064, 0.21, -1.955, 0.014, 1.893, 0.784, 0.0, 0.0]
goal_constraints:
  - name: hand_right_of_crate
    joint_constraints: []
    position_constraints:
      - header: {frame_id: world}
        link_name: hand
        target_point_offset: {x: 0.0, y: 0.0, z: 0.0}
        constraint_region:
          primitives:
            - type: 1
              dimensions: [0.002, 0.002, 0.002]
          primitive_poses:
            - position: {x: 0.49964, y: -0.21988, z: 0.50965}
              orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
        weight: 1.0
    orientation_constraints:
      - header: {frame_id: world}
        link_name: hand
        orientation: {x: 0.82867, y: -0.55974, z: -0.00018, w: 0.00005}
        absolute_x_axis_tolerance: 0.01
        absolute_y_axis_tolerance: 0.01
        absolute_z_axis_tolerance: 0.01
        parameterization: 1
        weight: 1.0
    visibility_constraints: []
group_name: arm
planner_id: RRTConnectkConfigDefault
allowed_planning_time: 5.0
