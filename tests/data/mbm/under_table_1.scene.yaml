# MotionBenchMaker-style problem under_table_1 (tests/data/mbm/generate.py).
name: under_table
robot_model_name: arm7
world:
  collision_objects:
  - id: top
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.5
      - 0.9
      - 0.04
    primitive_poses:
    - position:
      - 0.63
      - 0
      - 0.4
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: leg0
    header:
      frame_id: world
    primitives:
    - type: cylinder
      dimensions:
      - 0.38
      - 0.02
    primitive_poses:
    - position:
      - 0.41
      - -0.42
      - 0.19
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: leg1
    header:
      frame_id: world
    primitives:
    - type: cylinder
      dimensions:
      - 0.38
      - 0.02
    primitive_poses:
    - position:
      - 0.41
      - 0.42
      - 0.19
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: leg2
    header:
      frame_id: world
    primitives:
    - type: cylinder
      dimensions:
      - 0.38
      - 0.02
    primitive_poses:
    - position:
      - 0.85
      - -0.42
      - 0.19
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: leg3
    header:
      frame_id: world
    primitives:
    - type: cylinder
      dimensions:
      - 0.38
      - 0.02
    primitive_poses:
    - position:
      - 0.85
      - 0.42
      - 0.19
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
