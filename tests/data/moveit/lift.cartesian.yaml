# A moveit_msgs/srv/GetCartesianPath request (its YAML form) for arm7 in table.scene.yaml:
# from the scene's state (hand at x 0.499, y 0.220, z 0.510, pointing down), lift the
# hand 8 cm, then carry it 10 cm towards -y, the orientation held. Waypoints in 'world'.
# Written for cspace_ompl's tests.
header: {frame_id: world}
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7, finger_joint1, finger_joint2]
    position: [0.199, -0.064, 0.21, -1.955, 0.014, 1.893, 0.784, 0.0, 0.0]
group_name: arm
link_name: hand
waypoints:
  - position: {x: 0.49947, y: 0.21982, z: 0.5902}
    orientation: {x: -0.98202, y: 0.18878, z: -0.00027, w: 0.00015}
  - position: {x: 0.49947, y: 0.11982, z: 0.5902}
    orientation: {x: -0.98202, y: 0.18878, z: -0.00027, w: 0.00015}
max_step: 0.005
jump_threshold: 0.0
prismatic_jump_threshold: 0.0
revolute_jump_threshold: 0.0
avoid_collisions: true
path_constraints: {name: '', joint_constraints: [], position_constraints: [], orientation_constraints: [], visibility_constraints: []}
max_velocity_scaling_factor: 0.5
max_acceleration_scaling_factor: 0.5
