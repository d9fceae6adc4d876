# Performance scene 'bookshelf_tall' for the mesh-link 7-DoF arm (robots/arm7_mesh.urdf).
# Written by examples/perf/generate_perf_scenes.py; MoveIt PlanningScene layout.
name: bookshelf_tall
robot_model_name: arm7
world:
  collision_objects:
    - id: back
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.02, 0.5, 1.2]}]
      primitive_poses: [{position: [0.73, 0, 0.6], orientation: [0, 0, 0, 1]}]
    - id: left
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.28, 0.02, 1.2]}]
      primitive_poses: [{position: [0.59, 0.25, 0.6], orientation: [0, 0, 0, 1]}]
    - id: right
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.28, 0.02, 1.2]}]
      primitive_poses: [{position: [0.59, -0.25, 0.6], orientation: [0, 0, 0, 1]}]
    - id: board0
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.28, 0.5, 0.02]}]
      primitive_poses: [{position: [0.59, 0, 0.02], orientation: [0, 0, 0, 1]}]
    - id: board1
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.28, 0.5, 0.02]}]
      primitive_poses: [{position: [0.59, 0, 0.3], orientation: [0, 0, 0, 1]}]
    - id: board2
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.28, 0.5, 0.02]}]
      primitive_poses: [{position: [0.59, 0, 0.58], orientation: [0, 0, 0, 1]}]
    - id: board3
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.28, 0.5, 0.02]}]
      primitive_poses: [{position: [0.59, 0, 0.86], orientation: [0, 0, 0, 1]}]
    - id: board4
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.28, 0.5, 0.02]}]
      primitive_poses: [{position: [0.59, 0, 1.18], orientation: [0, 0, 0, 1]}]
