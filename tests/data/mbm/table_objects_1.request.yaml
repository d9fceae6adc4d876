# MotionBenchMaker-style problem table_objects_1 (tests/data/mbm/generate.py).
start_state:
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
  attached_collision_objects:
  - link_name: hand
    object:
      id: held_box
      header:
        frame_id: hand
      pose:
        position:
          x: 0.0
          y: 0.0
          z: 0.1
        orientation:
          x: 0.0
          y: 0.0
          z: 0.0
          w: 1.0
      primitives:
      - type: 1
        dimensions:
        - 0.04
        - 0.05
        - 0.06
      primitive_poses:
      - position:
          x: 0.0
          y: 0.0
          z: 0.0
        orientation:
          x: 0.0
          y: 0.0
          z: 0.0
          w: 1.0
      operation: 0
    touch_links:
    - hand
    - finger_left
    - finger_right
    weight: 0.0
  is_diff: false
goal_constraints:
- joint_constraints:
  - joint_name: joint1
    position: -1.98741
    tolerance_above: 0.001
    tolerance_below: 0.001
  - joint_name: joint2
    position: -0.797325
    tolerance_above: 0.001
    tolerance_below: 0.001
  - joint_name: joint3
    position: 2.31582
    tolerance_above: 0.001
    tolerance_below: 0.001
  - joint_name: joint4
    position: -1.33817
    tolerance_above: 0.001
    tolerance_below: 0.001
  - joint_name: joint5
    position: -0.433236
    tolerance_above: 0.001
    tolerance_below: 0.001
  - joint_name: joint6
    position: 1.684
    tolerance_above: 0.001
    tolerance_below: 0.001
  - joint_name: joint7
    position: 1.99749
    tolerance_above: 0.001
    tolerance_below: 0.001
group_name: arm
planner_id: RRTConnectkConfigDefault
allowed_planning_time: 5.0
workspace_parameters:
  header:
    frame_id: world
  min_corner:
    x: -1.0
    y: -1.0
    z: -1.0
  max_corner:
    x: 1.0
    y: 1.0
    z: 1.0
num_planning_attempts: 1
