# Performance problem bookshelf_tall #1 (MoveIt format).
name: bookshelf_tall_1
moveit:
  scene: bookshelf_tall.scene.yaml
  request: bookshelf_tall_1.request.yaml
  urdf: ../../../robots/arm7_mesh.urdf
  srdf: ../../../robots/arm7_mesh.srdf
  package_roots: [../../../robots]
planner: {name: RRTConnect, time: 1.0, seed: 1}
