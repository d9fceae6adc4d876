# MotionBenchMaker-style problem table_objects_1 (tests/data/mbm/generate.py).
name: table_objects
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
      - 1
      - 0.04
    primitive_poses:
    - position:
      - 0.6
      - 0
      - 0.23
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
      - 0.21
      - 0.02
    primitive_poses:
    - position:
      - 0.38
      - -0.47
      - 0.105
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
      - 0.21
      - 0.02
    primitive_poses:
    - position:
      - 0.38
      - 0.47
      - 0.105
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
      - 0.21
      - 0.02
    primitive_poses:
    - position:
      - 0.82
      - -0.47
      - 0.105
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
      - 0.21
      - 0.02
    primitive_poses:
    - position:
      - 0.82
      - 0.47
      - 0.105
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: crate
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.12
      - 0.2
      - 0.2
    primitive_poses:
    - position:
      - 0.55
      - 0
      - 0.35
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: bottle
    header:
      frame_id: world
    primitives:
    - type: cylinder
      dimensions:
      - 0.25
      - 0.035
    primitive_poses:
    - position:
      - 0.5
      - 0.25
      - 0.375
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: can
    header:
      frame_id: world
    primitives:
    - type: cylinder
      dimensions:
      - 0.12
      - 0.04
    primitive_poses:
    - position:
      - 0.65
      - -0.22
      - 0.31
      orientation:
      - 0
      - 0
      - 0
      - 1
  - id: book
    header:
      frame_id: world
    primitives:
    - type: box
      dimensions:
      - 0.2
      - 0.15
      - 0.05
    primitive_poses:
    - position:
      - 0.7
      - 0.15
      - 0.275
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
