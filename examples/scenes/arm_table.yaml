# A complete scene: every section of the format, with the defaults written out.
name: arm_table
description: The 7-DoF arm reaches over a crate on a table.
robot:
  urdf: ../../robots/arm7.urdf          # paths are relative to this file
  srdf: ../../robots/arm7.srdf          # groups, group states, disabled pairs
  package_roots: [../../robots]         # where package://NAME/... is looked up
  group: arm                            # an SRDF group, or: joints: [joint1, ...]
  fixed: {finger_joint1: 0.02}          # joints outside the group are held here
  # base: se2                           # optional virtual base (se2 | se3)
  # virtual_joint: from_srdf            # or {type: planar|floating|fixed}: the SRDF's root joint
  # bounds: {base: [[-2, 2], [-2, 2]]}  # translation bounds of planar/floating joints
workspace: [[-1.5, -1.5, 0.0], [1.5, 1.5, 2.0]]   # bounds for planar/floating joints
obstacles:
  - {name: table, type: box, size: [0.8, 1.2, 0.04], pose: {xyz: [0.65, 0.0, 0.2]}}
  - {name: crate, type: box, size: [0.15, 0.3, 0.3], pose: {xyz: [0.5, 0.0, 0.37]}}
  - name: bottle
    type: cylinder                      # radius + length, along the local z axis
    radius: 0.04
    length: 0.3
    pose: {xyz: [0.45, 0.3, 0.37], quat: [0, 0, 0, 1]}      # quaternion x, y, z, w
  - {name: ball, type: sphere, radius: 0.06, pose: {xyz: [0.45, -0.3, 0.28]}}
  - {name: rail, type: capsule, radius: 0.02, length: 0.6, pose: {xyz: [0.9, 0, 0.3], rpy: [1.5708, 0, 0]}}
  # - {name: part, type: mesh, file: meshes/part.stl, scale: [1, 1, 1], pose: {...}}
# attached:                             # shapes fixed to a link, posed in its frame
#   - {name: cup, link: hand, type: cylinder, radius: 0.03, length: 0.1, pose: {xyz: [0, 0, 0.12]}, touch_links: [finger_left, finger_right]}
self_collision:                         # or just: self_collision: auto
  enabled: true
  pairs: srdf                           # srdf: the SRDF's and adjacent pairs; auto: also the
                                        # sampled Always/Default ones (the default with no SRDF)
  padding: 0.0                          # metres added to the robot's geometry
  obstacle_padding: 0.0                 # metres added to every obstacle
  allowed: [[hand, rail]]               # pairs never checked (links or obstacles)
planner:
  name: RRTConnect
  time: 5.0                             # planning + simplification, seconds
  seed: 1
  simplify: true
  metric: wrapped                       # or naive
  resolution: 0.01                      # metres of robot-point motion between checks
  params: {range: 0.0}                  # passed to OMPL's setters (setRange, ...)
  trajectory:                           # limits for --trajectory (velocities: the URDF's)
    max_acceleration: {joint1: 3.0, joint2: 3.0, joint3: 3.0, joint4: 3.0, joint5: 5.0, joint6: 5.0, joint7: 5.0}
    # max_velocity: {joint1: 1.0}       # overrides the URDF's <limit velocity>
queries:
  - name: over_the_crate
    start: ready                        # an SRDF group state...
    goal:                               # ...or {joint: value}, or a list in column order
      {joint1: -0.74, joint2: 1.125, joint3: 1.206, joint4: -0.814, joint5: 0.035, joint6: 0.984, joint7: -2.395}
    tolerance: 0.001                    # goal ball radius (default 1e-6)
    expect: {solvable: true, max_length: 20.0}
expect: {solvable: true}                # scene-wide; a query's own expect overrides it
