# The same hand pose, in the subframe 'mark' of 'probe', attached to link1: it turns
# with joint1, so the goal frame is evaluated at each state.
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7, finger_joint1, finger_joint2]
    position: [0.199, -0.064, 0.21, -1.955, 0.014, 1.893, 0.784, 0.0, 0.0]
  attached_collision_objects:
    - link_name: link1
      object:
        header: {frame_id: link1}
        id: probe
        pose:
          position: {x: 0.0, y: 0.0, z: 0.1}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
        primitives: [{type: 2, dimensions: [0.005]}]
        primitive_poses: [{position: {x: 0.0, y: 0.0, z: 0.0}, orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}}]
        subframe_names: [mark]
        subframe_poses:
          - position: {x: 0.2, y: 0.0, z: 0.05}
            orientation: {x: 0.0, y: 0.3826834324, z: 0.0, w: 0.9238795325}
        operation: 0
      touch_links: [link0, link2]
goal_constraints:
  - position_constraints:
      - header: {frame_id: probe/mark}
        link_name: hand
        constraint_region:
          primitives: [{type: 2, dimensions: [0.002]}]
          primitive_poses: [{position: [0.21451, -0.11783, 0.25644], orientation: [0, 0, 0, 1]}]
    orientation_constraints:
      - header: {frame_id: probe/mark}
        link_name: hand
        orientation: [0.8128, -0.43937, 0.33648, -0.18192]
        absolute_x_axis_tolerance: 0.01
        absolute_y_axis_tolerance: 0.01
        absolute_z_axis_tolerance: 0.01
        parameterization: 1
group_name: arm
allowed_planning_time: 3.0
