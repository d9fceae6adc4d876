# From the lower compartment of the bookshelf (shelf.scene.yaml) to the one above it.
# The straight joint-space line drives the hand through the middle board, so the
# planner has to back out of the shelf and reach in again. robowflex-style layout;
# the goal leaves some tolerances out (they default to 1e-3).
start_state:
  joint_state:
    name: [joint1, joint2, joint3, joint4, joint5, joint6, joint7, finger_joint1, finger_joint2]
    position: [1.327, -1.099, -1.149, -2.397, -2.6, 2.474, 0.785, 0.0, 0.0]
goal_constraints:
  - joint_constraints:
      - {joint_name: joint1, position: 1.108}
      - {joint_name: joint2, position: -0.624}
      - {joint_name: joint3, position: -0.843, tolerance_above: 0.01, tolerance_below: 0.01}
      - {joint_name: joint4, position: -1.84}
      - {joint_name: joint5, position: -1.516}
      - {joint_name: joint6, position: 2.8}
      - {joint_name: joint7, position: 0.785}
group_name: arm
planner_id: RRTConnect
allowed_planning_time: 5
