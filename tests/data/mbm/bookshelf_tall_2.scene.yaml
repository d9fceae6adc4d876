# MotionBenchMaker-style problem bookshelf_tall_2 (tests/data/mbm/generate.py).
name: bookshelf_tall
robot_model_name: arm7
world:
  collision_objects:
  - id: back
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.02
      - 0.5
      - 1.2
    primitive_poses:
    - position:
      - 0.73
      - 0
      - 0.6
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: left
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.28
      - 0.02
      - 1.2
    primitive_poses:
    - position:
      - 0.59
      - 0.25
      - 0.6
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: right
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.28
      - 0.02
      - 1.2
    primitive_poses:
    - position:
      - 0.59
      - -0.25
      - 0.6
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: board0
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.28
      - 0.5
      - 0.02
    primitive_poses:
    - position:
      - 0.59
      - 0
      - 0.02
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: board1
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.28
      - 0.5
      - 0.02
    primitive_poses:
    - position:
      - 0.59
      - 0
      - 0.3
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: board2
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.28
      - 0.5
      - 0.02
    primitive_poses:
    - position:
      - 0.59
      - 0
      - 0.58
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: board3
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.28
      - 0.5
      - 0.02
    primitive_poses:
    - position:
      - 0.59
      - 0
      - 0.86
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: board4
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.28
      - 0.5
      - 0.02
    primitive_poses:
    - position:
      - 0.59
      - 0
      - 1.18
      orientation:
      - 0
      - 0
      - 0
      - 1
robot_state:
  joint_state:
    header:
      frame_id: world
    name:
    - joint1
    - joint2
    - joint3
    - joint4
    - joint5
    - joint6
    - joint7
    - finger_joint1
    - finger_joint2
    position:
    - 0
    - -0.785
    - 0
    - -2.356
    - 0
    - 1.571
    - 0.785
    - 0.065
    - 0.065
  multi_dof_joint_state:
    header:
      frame_id: world
    joint_names:
    - virtual_joint
    transforms:
    - translation:
        x: 0.0
        y: 0.0
        z: 0.0
      rotation:
        x: 0.0
        y: 0.0
        z: 0.0
        w: 1.0
  attached_collision_objects: []
  is_diff: false
