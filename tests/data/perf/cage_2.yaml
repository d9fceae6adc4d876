# Performance problem cage #2 (MoveIt format).
name: cage_2
moveit:
  scene: cage.scene.yaml
  request: cage_2.request.yaml
  urdf: ../../../robots/arm7_mesh.urdf
  srdf: ../../../robots/arm7_mesh.srdf
  package_roots: [../../../robots]
planner: {name: RRTConnect, time: 1.0, seed: 1}
