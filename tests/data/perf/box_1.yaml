# Performance problem box #1 (MoveIt format).
name: box_1
moveit:
  scene: box.scene.yaml
  request: box_1.request.yaml
  urdf: ../../../robots/arm7_mesh.urdf
  srdf: ../../../robots/arm7_mesh.srdf
  package_roots: [../../../robots]
planner: {name: RRTConnect, time: 1.0, seed: 1}
