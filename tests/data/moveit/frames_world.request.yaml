# The same hand pose, in the subframe 'slot' of the world object 'tray' (static).
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7, finger_joint1, finger_joint2]
    position: [0.199, -0.064, 0.21, -1.955, 0.014, 1.893, 0.784, 0.0, 0.0]
goal_constraints:
  - position_constraints:
      - header: {frame_id: tray/slot}
        link_name: hand
        constraint_region:
          primitives: [{type: 2, dimensions: [0.002]}]
          primitive_poses: [{position: [0.91295, -0.04035, -0.09636], orientation: [0, 0, 0, 1]}]
    orientation_constraints:
      - header: {frame_id: tray/slot}
        link_name: hand
        orientation: [-0.46355, 0.5341, -0.53383, -0.46355]
        absolute_x_axis_tolerance: 0.01
        absolute_y_axis_tolerance: 0.01
        absolute_z_axis_tolerance: 0.01
        parameterization: 1
group_name: arm
allowed_planning_time: 3.0
