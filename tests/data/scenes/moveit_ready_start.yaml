# SRDF group states work in MoveIt problems too: start from "ready" instead of
# the request's start state.
name: moveit_ready_start
moveit:
  scene: ../moveit/table.scene.yaml
  request: ../moveit/table.request.yaml
  urdf: ../../../robots/arm7.urdf
  srdf: ../../../robots/arm7.srdf
  start: ready
planner: {name: RRTConnect, time: 5.0, seed: 2}
expect: {solvable: true}
