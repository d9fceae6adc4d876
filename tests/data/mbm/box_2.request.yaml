# MotionBenchMaker-style problem box_2 (tests/data/mbm/generate.py).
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
  attached_collision_objects: []
  is_diff: false
goal_constraints:
- joint_constraints:
  - joint_name: joint1
    position: 2.18888
    tolerance_above: 0.001
    tolerance_below: 0.001
  - joint_name: joint2
    position: 1.69231
    tolerance_above: 0.001
    tolerance_below: 0.001
  - joint_name: joint3
    position: -1.96949
    tolerance_above: 0.001
    tolerance_below: 0.001
  - joint_name: joint4
    position: -2.19867
    tolerance_above: 0.001
    tolerance_below: 0.001
  - joint_name: joint5
    position: -2.58168
    tolerance_above: 0.001
    tolerance_below: 0.001
  - joint_name: joint6
    position: 2.57306
    tolerance_above: 0.001
    tolerance_below: 0.001
  - joint_name: joint7
    position: -0.251925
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
