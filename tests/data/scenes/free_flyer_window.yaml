# SE(3): the free-flyer passes through a 0.6 m square window in a wall.
name: free_flyer_window
robot:
  urdf: ../../../robots/free_flyer.urdf
workspace: [[-2.0, -1.5, -0.5], [2.0, 1.5, 1.5]]
obstacles:
  - {name: left, type: box, size: [0.1, 1.2, 2.0], pose: {xyz: [0.0, -0.9, 0.5]}}
  - {name: right, type: box, size: [0.1, 1.2, 2.0], pose: {xyz: [0.0, 0.9, 0.5]}}
  - {name: top, type: box, size: [0.1, 0.6, 0.7], pose: {xyz: [0.0, 0.0, 1.15]}}
  - {name: bottom, type: box, size: [0.1, 0.6, 0.7], pose: {xyz: [0.0, 0.0, -0.15]}}
queries:
  - name: through_the_window
    start: [-1.2, 0.3, 0.4, 0.0, 0.0, 0.0, 1.0]
    goal: [1.2, -0.3, 0.6, 0.0, 0.0, 0.7071068, 0.7071068]
    expect: {solvable: true}
planner: {name: RRTConnect, time: 4.0, seed: 3}
