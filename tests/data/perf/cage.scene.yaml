# Performance scene 'cage' for the mesh-link 7-DoF arm (robots/arm7_mesh.urdf).
# Written by examples/perf/generate_perf_scenes.py; MoveIt PlanningScene layout.
name: cage
robot_model_name: arm7
world:
  collision_objects:
    - id: bar0
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.6, 0.012]}]
      primitive_poses: [{position: [0.921731, 0.091844, 0.3], orientation: [0, 0, 0, 1]}]
    - id: bar1
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.6, 0.012]}]
      primitive_poses: [{position: [0.791844, 0.221731, 0.3], orientation: [0, 0, 0, 1]}]
    - id: bar2
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.6, 0.012]}]
      primitive_poses: [{position: [0.608156, 0.221731, 0.3], orientation: [0, 0, 0, 1]}]
    - id: bar3
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.6, 0.012]}]
      primitive_poses: [{position: [0.478269, 0.091844, 0.3], orientation: [0, 0, 0, 1]}]
    - id: bar4
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.6, 0.012]}]
      primitive_poses: [{position: [0.478269, -0.091844, 0.3], orientation: [0, 0, 0, 1]}]
    - id: bar5
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.6, 0.012]}]
      primitive_poses: [{position: [0.608156, -0.221731, 0.3], orientation: [0, 0, 0, 1]}]
    - id: bar6
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.6, 0.012]}]
      primitive_poses: [{position: [0.791844, -0.221731, 0.3], orientation: [0, 0, 0, 1]}]
    - id: bar7
      header: {frame_id: link0}
      primitives: [{type: cylinder, dimensions: [0.6, 0.012]}]
      primitive_poses: [{position: [0.921731, -0.091844, 0.3], orientation: [0, 0, 0, 1]}]
    - id: roof
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.54, 0.54, 0.02]}]
      primitive_poses: [{position: [0.7, 0, 0.61], orientation: [0, 0, 0, 1]}]
    - id: floor
      header: {frame_id: link0}
      primitives: [{type: box, dimensions: [0.54, 0.54, 0.02]}]
      primitive_poses: [{position: [0.7, 0, 0.01], orientation: [0, 0, 0, 1]}]
