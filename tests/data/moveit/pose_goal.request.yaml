# A pose goal (position + orientation constraints on the hand), MoveIt 1 style (no
# parameterization: XYZ Euler angles), vectors as flow lists.
group_name: arm
start_state:
  joint_state:
    name: [joint1]
    position: [0.0]
goal_constraints:
  - joint_constraints: []
    position_constraints:
      - header: {frame_id: link0}
        link_name: hand
        constraint_region:
          primitives: [{type: 2, dimensions: [0.01]}]
          primitive_poses: [{position: [0.5, 0.0, 0.5], orientation: [0, 0, 0, 1]}]
        weight: 1.0
    orientation_constraints:
      - header: {frame_id: link0}
        link_name: hand
        orientation: [1, 0, 0, 0]
        absolute_x_axis_tolerance: 0.01
        absolute_y_axis_tolerance: 0.01
        absolute_z_axis_tolerance: 0.01
        weight: 1.0
