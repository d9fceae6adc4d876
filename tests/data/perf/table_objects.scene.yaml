# Performance scene 'table_objects' for the mesh-link 7-DoF arm (robots/arm7_mesh.urdf).
# Written by examples/perf/generate_perf_scenes.py; MoveIt PlanningScene layout.
name: table_objects
robot_model_name: arm7
world:
  collision_objects:
    - id: top
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.5, 1, 0.04]}]
      primitive_poses: [{position: [0.6, 0, 0.23], orientation: [0, 0, 0, 1]}]
    - id: leg0
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.21, 0.02]}]
      primitive_poses: [{position: [0.38, -0.47, 0.105], orientation: [0, 0, 0, 1]}]
    - id: leg1
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.21, 0.02]}]
      primitive_poses: [{position: [0.38, 0.47, 0.105], orientation: [0, 0, 0, 1]}]
    - id: leg2
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.21, 0.02]}]
      primitive_poses: [{position: [0.82, -0.47, 0.105], orientation: [0, 0, 0, 1]}]
    - id: leg3
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.21, 0.02]}]
      primitive_poses: [{position: [0.82, 0.47, 0.105], orientation: [0, 0, 0, 1]}]
    - id: crate
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.12, 0.2, 0.2]}]
      primitive_poses: [{position: [0.55, 0, 0.35], orientation: [0, 0, 0, 1]}]
    - id: bottle
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.25, 0.035]}]
      primitive_poses: [{position: [0.5, 0.25, 0.375], orientation: [0, 0, 0, 1]}]
    - id: can
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.12, 0.04]}]
      primitive_poses: [{position: [0.65, -0.22, 0.31], orientation: [0, 0, 0, 1]}]
    - id: book
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.2, 0.15, 0.05]}]
      primitive_poses: [{position: [0.7, 0.15, 0.275], orientation: [0, 0, 0, 1]}]
