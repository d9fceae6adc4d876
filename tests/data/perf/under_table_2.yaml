# Performance problem under_table #2 (MoveIt format).
name: under_table_2
moveit:
  scene: under_table.scene.yaml
  request: under_table_2.request.yaml
  urdf: ../../../robots/arm7_mesh.urdf
  srdf: ../../../robots/arm7_mesh.srdf
  package_roots: [../../../robots]
planner: {name: RRTConnect, time: 1.0, seed: 1}
