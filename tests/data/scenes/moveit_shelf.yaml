# A MoveIt problem: move the hand from the lower compartment of a tall, thin
# bookshelf to the one above; the straight line goes through the middle board.
name: moveit_shelf
moveit:
  scene: ../moveit/shelf.scene.yaml
  request: ../moveit/shelf.request.yaml
  urdf: ../../../robots/arm7_mesh.urdf
  srdf: ../../../robots/arm7_mesh.srdf
  package_roots: [../../../robots]
planner: {name: RRTConnect, time: 8.0, seed: 1}
expect: {solvable: true}
