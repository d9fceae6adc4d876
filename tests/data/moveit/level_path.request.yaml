# From table.request.yaml's start (left of the crate) to a hand pose nearer the base, with path constraints: keep the hand pointing down (x, y within 0.05 rad,
# free about its z axis: tolerance >= pi) and at a height of 0.51 m within 5 mm (a
# 1 cm thin box, wide in x and y). The goal is a pose too (free about z).
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7, finger_joint1, finger_joint2]
    position: [0.199, -0.064, 0.21, -1.955, 0.014, 1.893, 0.784, 0.0, 0.0]
goal_constraints:
  - position_constraints:
      - header: {frame_id: world}
        link_name: hand
        constraint_region:
          primitives: [{type: 2, dimensions: [0.002]}]
          primitive_poses: [{position: [0.35, 0.3, 0.51], orientation: [0, 0, 0, 1]}]
    orientation_constraints:
      - header: {frame_id: world}
        link_name: hand
        orientation: [1, 0, 0, 0]
        absolute_x_axis_tolerance: 0.01
        absolute_y_axis_tolerance: 0.01
        absolute_z_axis_tolerance: 3.1416
        parameterization: 1
path_constraints:
  name: level_and_height
  orientation_constraints:
    - header: {frame_id: world}
      link_name: hand
      orientation: {x: 1.0, y: 0.0, z: 0.0, w: 0.0}
      absolute_x_axis_tolerance: 0.05
      absolute_y_axis_tolerance: 0.05
      absolute_z_axis_tolerance: 3.1416
      parameterization: 1
  position_constraints:
    - header: {frame_id: world}
      link_name: hand
      constraint_region:
        primitives: [{type: 1, dimensions: [4.0, 4.0, 0.01]}]
        primitive_poses: [{position: [0.0, 0.0, 0.51], orientation: [0, 0, 0, 1]}]
group_name: arm
allowed_planning_time: 5.0
