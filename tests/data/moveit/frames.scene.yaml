# Named frames for goal constraints (tests/test_moveit_pose_goals.py), arm7: a fixed
# frame 'goal_frame' (0.3, -0.1, 0.2) from link0, turned 30 deg about z, and a small
# tray posed in that frame, with a subframe 'slot' (0.1, 0.2, 0.3) from the tray,
# turned 90 deg about x. Written for cspace_ompl's tests (MoveIt PlanningScene YAML).
name: frames
robot_model_name: arm7
is_diff: false
fixed_frame_transforms:
  - header: {frame_id: link0}
    child_frame_id: goal_frame
    transform:
      translation: {x: 0.3, y: -0.1, z: 0.2}
      rotation: {x: 0.0, y: 0.0, z: 0.2588190451, w: 0.9659258263}
robot_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7, finger_joint1, finger_joint2]
    position: [0.199, -0.064, 0.21, -1.955, 0.014, 1.893, 0.784, 0.0, 0.0]
world:
  collision_objects:
    - header: {frame_id: goal_frame}
      id: tray
      pose:
        position: {x: -0.9, y: -0.5, z: 0.05}
        orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      primitives:
        - {type: 1, dimensions: [0.1, 0.1, 0.02]}
      primitive_poses:
        - position: {x: 0.0, y: 0.0, z: 0.0}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      subframe_names: [slot]
      subframe_poses:
        - position: {x: 0.1, y: 0.2, z: 0.3}
          orientation: {x: 0.7071067812, y: 0.0, z: 0.0, w: 0.7071067812}
      operation: 0
