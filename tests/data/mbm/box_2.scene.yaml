# MotionBenchMaker-style problem box_2 (tests/data/mbm/generate.py).
name: box
robot_model_name: arm7
world:
  collision_objects:
  - id: bottom
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.36
      - 0.36
      - 0.02
    primitive_poses:
    - position:
      - 0.55
      - 0
      - 0.01
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: wall_n
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.36
      - 0.02
      - 0.28
    primitive_poses:
    - position:
      - 0.55
      - 0.18
      - 0.14
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: wall_s
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.36
      - 0.02
      - 0.28
    primitive_poses:
    - position:
      - 0.55
      - -0.18
      - 0.14
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: wall_e
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.02
      - 0.36
      - 0.28
    primitive_poses:
    - position:
      - 0.73
      - 0
      - 0.14
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: wall_w
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.02
      - 0.36
      - 0.28
    primitive_poses:
    - position:
      - 0.37
      - 0
      - 0.14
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
