# Performance scene 'bookshelf_thin' for the mesh-link 7-DoF arm (robots/arm7_mesh.urdf).
# Written by examples/perf/generate_perf_scenes.py; MoveIt PlanningScene layout.
name: bookshelf_thin
robot_model_name: arm7
world:
  collision_objects:
    - id: back
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.02, 0.3, 1]}]
      primitive_poses: [{position: [0.75, 0, 0.5], orientation: [0, 0, 0, 1]}]
    - id: left
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.3, 0.02, 1]}]
      primitive_poses: [{position: [0.6, 0.15, 0.5], orientation: [0, 0, 0, 1]}]
    - id: right
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.3, 0.02, 1]}]
      primitive_poses: [{position: [0.6, -0.15, 0.5], orientation: [0, 0, 0, 1]}]
    - id: board0
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.3, 0.3, 0.02]}]
      primitive_poses: [{position: [0.6, 0, 0.02], orientation: [0, 0, 0, 1]}]
    - id: board1
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.3, 0.3, 0.02]}]
      primitive_poses: [{position: [0.6, 0, 0.34], orientation: [0, 0, 0, 1]}]
    - id: board2
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.3, 0.3, 0.02]}]
      primitive_poses: [{position: [0.6, 0, 0.66], orientation: [0, 0, 0, 1]}]
    - id: board3
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.3, 0.3, 0.02]}]
      primitive_poses: [{position: [0.6, 0, 0.98], orientation: [0, 0, 0, 1]}]
