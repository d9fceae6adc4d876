# A table in front of arm7 (robots/arm7.urdf) with a crate, a bottle and a ball on it,
# in the layout MoveIt writes a moveit_msgs/PlanningScene as YAML (mapping style:
# {x, y, z} points, integer primitive types). Written for cspace_ompl's tests.
#
# Frames: the table is in the root link's frame 'link0', the crate in 'world', the ball
# has no frame id (all three mean the root frame). The table is one object of five
# shapes (top, four legs), so it becomes the obstacles table/0 .. table/4.
name: table
robot_model_name: arm7
is_diff: false
fixed_frame_transforms:
  - header: {frame_id: link0}
    child_frame_id: link0
    transform:
      translation: {x: 0.0, y: 0.0, z: 0.0}
      rotation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
link_padding:
  - {link_name: link0, padding: 0.0}
  - {link_name: hand, padding: 0.0}
link_scale:
  - {link_name: link0, scale: 1.0}
  - {link_name: hand, scale: 1.0}
object_colors:
  - id: table
    color: {r: 0.55, g: 0.35, b: 0.2, a: 1.0}
robot_state:
  is_diff: false
  joint_state:
    header: {frame_id: link0}
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7, finger_joint1, finger_joint2]
    position: [0.199, -0.064, 0.21, -1.955, 0.014, 1.893, 0.784, 0.0, 0.0]
    velocity: []
    effort: []
  multi_dof_joint_state:
    header: {frame_id: link0}
    joint_names: []
    transforms: []
    twist: []
    wrench: []
  attached_collision_objects: []
world:
  collision_objects:
    - header: {frame_id: link0}
      id: table
      pose:
        position: {x: 0.55, y: 0.0, z: 0.0}
        orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      primitives:
        - type: 1  # BOX: the top, 0.5 deep, 0.9 wide, 4 cm thick; its surface at z = 0.30
          dimensions: [0.5, 0.9, 0.04]
        - type: 3  # CYLINDER legs: [height, radius]
          dimensions: [0.26, 0.02]
        - type: 3
          dimensions: [0.26, 0.02]
        - type: 3
          dimensions: [0.26, 0.02]
        - type: 3
          dimensions: [0.26, 0.02]
      primitive_poses:
        - position: {x: 0.0, y: 0.0, z: 0.28}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
        - position: {x: 0.21, y: 0.41, z: 0.13}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
        - position: {x: 0.21, y: -0.41, z: 0.13}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
        - position: {x: -0.21, y: 0.41, z: 0.13}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
        - position: {x: -0.21, y: -0.41, z: 0.13}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      operation: 0
    - header: {frame_id: world}
      id: crate
      pose:
        position: {x: 0.5, y: 0.0, z: 0.3}
        orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      primitives:
        - type: 1
          dimensions: [0.14, 0.14, 0.16]
      primitive_poses:
        - position: {x: 0.0, y: 0.0, z: 0.08}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      subframe_names: []
      subframe_poses: []
      operation: 0
    - header: {frame_id: link0}
      id: bottle
      pose:
        position: {x: 0.62, y: -0.08, z: 0.42}
        orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      primitives:
        - type: 3  # CYLINDER [height, radius]: 24 cm tall, 3.5 cm radius
          dimensions: [0.24, 0.035]
      primitive_poses:
        - position: {x: 0.0, y: 0.0, z: 0.0}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      operation: 0
    - id: ball
      primitives:
        - type: 2  # SPHERE [radius]
          dimensions: [0.05]
      primitive_poses:
        - position: {x: 0.4, y: 0.17, z: 0.35}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
  octomap:
    header: {frame_id: link0}
    origin:
      position: {x: 0.0, y: 0.0, z: 0.0}
      orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
    octomap:
      header: {frame_id: link0}
      binary: true
      id: OcTree
      resolution: 0.02
      data: []
allowed_collision_matrix:
  entry_names: [link0, link1, table, crate]
  entry_values:
    - enabled: [false, true, true, false]
    - enabled: [true, false, false, false]
    - enabled: [true, false, false, true]
    - enabled: [false, false, true, false]
