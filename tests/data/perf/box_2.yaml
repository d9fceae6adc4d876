# Performance problem box #2 (MoveIt format).
name: box_2
moveit:
  scene: box.scene.yaml
  request: box_2.request.yaml
  urdf: ../../../robots/arm7_mesh.urdf
  srdf: ../../../robots/arm7_mesh.srdf
  package_roots: [../../../robots]
planner: {name: RRTConnect, time: 1.0, seed: 1}
