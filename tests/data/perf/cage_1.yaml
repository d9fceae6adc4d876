# Performance problem cage #1 (MoveIt format).
name: cage_1
moveit:
  scene: cage.scene.yaml
  request: cage_1.request.yaml
  urdf: ../../../robots/arm7_mesh.urdf
  srdf: ../../../robots/arm7_mesh.srdf
  package_roots: [../../../robots]
planner: {name: RRTConnect, time: 1.0, seed: 1}
