# Performance scene 'under_table' for the mesh-link 7-DoF arm (robots/arm7_mesh.urdf).
# Written by examples/perf/generate_perf_scenes.py; MoveIt PlanningScene layout.
name: under_table
robot_model_name: arm7
world:
  collision_objects:
    - id: top
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.5, 0.9, 0.04]}]
      primitive_poses: [{position: [0.63, 0, 0.4], orientation: [0, 0, 0, 1]}]
    - id: leg0
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.38, 0.02]}]
      primitive_poses: [{position: [0.41, -0.42, 0.19], orientation: [0, 0, 0, 1]}]
    - id: leg1
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.38, 0.02]}]
      primitive_poses: [{position: [0.41, 0.42, 0.19], orientation: [0, 0, 0, 1]}]
    - id: leg2
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.38, 0.02]}]
      primitive_poses: [{position: [0.85, -0.42, 0.19], orientation: [0, 0, 0, 1]}]
    - id: leg3
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.38, 0.02]}]
      primitive_poses: [{position: [0.85, 0.42, 0.19], orientation: [0, 0, 0, 1]}]
