# Performance problem bookshelf_thin #1 (MoveIt format).
name: bookshelf_thin_1
moveit:
  scene: bookshelf_thin.scene.yaml
  request: bookshelf_thin_1.request.yaml
  urdf: ../../../robots/arm7_mesh.urdf
  srdf: ../../../robots/arm7_mesh.srdf
  package_roots: [../../../robots]
planner: {name: RRTConnect, time: 1.0, seed: 1}
