# Performance problem table_objects #2 (MoveIt format).
name: table_objects_2
moveit:
  scene: table_objects.scene.yaml
  request: table_objects_2.request.yaml
  urdf: ../../../robots/arm7_mesh.urdf
  srdf: ../../../robots/arm7_mesh.srdf
  package_roots: [../../../robots]
planner: {name: RRTConnect, time: 1.0, seed: 1}
