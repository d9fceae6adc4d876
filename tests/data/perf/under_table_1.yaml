# Performance problem under_table #1 (MoveIt format).
name: under_table_1
moveit:
  scene: under_table.scene.yaml
  request: under_table_1.request.yaml
  urdf: ../../../robots/arm7_mesh.urdf
  srdf: ../../../robots/arm7_mesh.srdf
  package_roots: [../../../robots]
planner: {name: RRTConnect, time: 1.0, seed: 1}
