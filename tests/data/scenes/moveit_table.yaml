# A MoveIt problem in the suite: PlanningScene + MotionPlanRequest YAML files
# (written here), the arm's URDF and SRDF. The hand must lift over the crate.
name: moveit_table
moveit:
  scene: ../moveit/table.scene.yaml
  request: ../moveit/table.request.yaml
  urdf: ../../../robots/arm7.urdf
  srdf: ../../../robots/arm7.srdf
planner: {name: RRTConnect, time: 5.0, seed: 1}
expect: {solvable: true}
