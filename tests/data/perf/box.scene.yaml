# Performance scene 'box' for the mesh-link 7-DoF arm (robots/arm7_mesh.urdf).
# Written by examples/perf/generate_perf_scenes.py; MoveIt PlanningScene layout.
name: box
robot_model_name: arm7
world:
  collision_objects:
    - id: bottom
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.36, 0.36, 0.02]}]
      primitive_poses: [{position: [0.55, 0, 0.01], orientation: [0, 0, 0, 1]}]
    - id: wall_n
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.36, 0.02, 0.28]}]
      primitive_poses: [{position: [0.55, 0.18, 0.14], orientation: [0, 0, 0, 1]}]
    - id: wall_s
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.36, 0.02, 0.28]}]
      primitive_poses: [{position: [0.55, -0.18, 0.14], orientation: [0, 0, 0, 1]}]
    - id: wall_e
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.02, 0.36, 0.28]}]
      primitive_poses: [{position: [0.73, 0, 0.14], orientation: [0, 0, 0, 1]}]
    - id: wall_w
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.02, 0.36, 0.28]}]
      primitive_poses: [{position: [0.37, 0, 0.14], orientation: [0, 0, 0, 1]}]
