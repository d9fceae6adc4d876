# The same goal for the tool point 0.1 m beyond the hand (target_point_offset), given
# in the frame of link1, which turns with joint1 (so it is evaluated at each state),
# as a sphere of radius 2 mm; vectors as [x, y, z] flow lists (robowflex style);
# joint7 also held inside [0.7, 0.9] by a joint constraint in the same goal.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7, finger_joint1, finger_joint2]
    position: [0.199, -0.064, 0.21, -1.955, 0.014, 1.893, 0.784, 0.0, 0.0]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint7, position: 0.8, tolerance_above: 0.1, tolerance_below: 0.1, weight: 1.0}
    position_constraints:
      - header: {frame_id: link1}
        link_name: hand
        target_point_offset: [0.0, 0.0, 0.1]
        constraint_region:
          primitives: [{type: 2, dimensions: [0.002]}]
          primitive_poses: [{position: [0.53297, -0.11783, 0.07965], orientation: [0, 0, 0, 1]}]
        weight: 1.0
    orientation_constraints:
      - header: {frame_id: link1}
        link_name: hand
        orientation: [0.87969, -0.47554, -0.00018, 0.00007]
        absolute_x_axis_tolerance: 0.01
        absolute_y_axis_tolerance: 0.01
        absolute_z_axis_tolerance: 0.01
        weight: 1.0
group_name: arm
allowed_planning_time: 5.0
