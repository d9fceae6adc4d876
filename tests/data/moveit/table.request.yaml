# Reach from the left of the crate on the table to its right (table.scene.yaml).
# The straight joint-space line sweeps the hand through the crate, so the planner
# has to lift the hand over it. moveit_msgs/MotionPlanRequest layout (mapping style).
workspace_parameters:
  header: {frame_id: link0}
  min_corner: {x: -1.0, y: -1.0, z: -1.0}
  max_corner: {x: 1.0, y: 1.0, z: 1.0}
start_state:
  is_diff: false
  joint_state:
    header: {frame_id: link0}
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7, finger_joint1, finger_joint2]
    position: [0.199, -0.064, 0.21, -1.955, 0.014, 1.893, 0.784, 0.0, 0.0]
  multi_dof_joint_state:
    joint_names: []
    transforms: []
  attached_collision_objects: []
goal_constraints:
  - name: right_of_crate
    joint_constraints:
      - {joint_name: joint1, position: -0.197, tolerance_above: 0.001, tolerance_below: 0.001, weight: 1.0}
      - {joint_name: joint2, position: -0.063, tolerance_above: 0.001, tolerance_below: 0.001, weight: 1.0}
      - {joint_name: joint3, position: -0.212, tolerance_above: 0.001, tolerance_below: 0.001, weight: 1.0}
      - {joint_name: joint4, position: -1.955, tolerance_above: 0.001, tolerance_below: 0.001, weight: 1.0}
      - {joint_name: joint5, position: -0.014, tolerance_above: 0.001, tolerance_below: 0.001, weight: 1.0}
      - {joint_name: joint6, position: 1.893, tolerance_above: 0.001, tolerance_below: 0.001, weight: 1.0}
      - {joint_name: joint7, position: 0.784, tolerance_above: 0.002, tolerance_below: 0.001, weight: 1.0}
    position_constraints: []
    orientation_constraints: []
    visibility_constraints: []
path_constraints:
  name: ""
  joint_constraints: []
  position_constraints: []
  orientation_constraints: []
  visibility_constraints: []
trajectory_constraints:
  constraints: []
pipeline_id: ompl
planner_id: RRTConnectkConfigDefault
group_name: arm
num_planning_attempts: 1
allowed_planning_time: 5.0
max_velocity_scaling_factor: 1.0
max_acceleration_scaling_factor: 1.0
