# Performance problem bookshelf_small #2 (MoveIt format).
name: bookshelf_small_2
moveit:
  scene: bookshelf_small.scene.yaml
  request: bookshelf_small_2.request.yaml
  urdf: ../../../robots/arm7_mesh.urdf
  srdf: ../../../robots/arm7_mesh.srdf
  package_roots: [../../../robots]
planner: {name: RRTConnect, time: 1.0, seed: 1}
