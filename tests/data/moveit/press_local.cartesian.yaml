# GetCartesianPath in the link's own frame (header.frame_id == link_name): each waypoint
# is relative to the pose reached at the one before it. The hand points down, so +z of
# the hand is down: it presses 25 cm towards the table and stops above the ball
# (radius 5 cm at x 0.40, y 0.17, z 0.35), at 0.34 of the way. No start_state: the
# scene's robot state is the start.
header: {frame_id: hand}
group_name: arm
link_name: hand
waypoints:
  - position: {x: 0.0, y: 0.0, z: 0.25}
    orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
max_step: 0.005
jump_threshold: 2.0
avoid_collisions: true
