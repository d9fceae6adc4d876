# A small, tall, thin bookshelf in front of arm7 (robots/arm7.urdf): a back panel, two
# sides and three boards, 0.5 m wide, 0.3 m deep, 1 m tall, its open front facing the
# robot at x = 0.47. Written for cspace_ompl's tests in the compact layout robowflex and
# MotionBenchMaker write (flow lists [x, y, z] and [x, y, z, w], primitive type names).
#
# The object pose places the shelf; the primitive poses are relative to it (MoveIt >= 1.1.6).
name: shelf
robot_model_name: arm7
robot_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7, finger_joint1, finger_joint2]
    position: [1.327, -1.099, -1.149, -2.397, -2.6, 2.474, 0.785, 0.0, 0.0]
world:
  collision_objects:
    - id: shelf
      header: {frame_id: link0}
      pose: {position: [0.62, 0.0, 0.0], orientation: [0, 0, 0, 1]}
      primitives:
        - {type: box, dimensions: [0.02, 0.5, 1.0]}   # back
        - {type: box, dimensions: [0.3, 0.02, 1.0]}   # left side
        - {type: box, dimensions: [0.3, 0.02, 1.0]}   # right side
        - {type: box, dimensions: [0.3, 0.5, 0.02]}   # bottom board
        - {type: box, dimensions: [0.3, 0.5, 0.02]}   # middle board
        - {type: box, dimensions: [0.3, 0.5, 0.02]}   # top board
      primitive_poses:
        - {position: [0.14, 0.0, 0.5], orientation: [0, 0, 0, 1]}
        - {position: [0.0, 0.25, 0.5], orientation: [0, 0, 0, 1]}
        - {position: [0.0, -0.25, 0.5], orientation: [0, 0, 0, 1]}
        - {position: [0.0, 0.0, 0.35], orientation: [0, 0, 0, 1]}
        - {position: [0.0, 0.0, 0.65], orientation: [0, 0, 0, 1]}
        - {position: [0.0, 0.0, 0.95], orientation: [0, 0, 0, 1]}
allowed_collision_matrix:
  entry_names: [link0, link1, shelf]
  entry_values:
    - [false, true, false]
    - [true, false, false]
    - [false, false, false]
