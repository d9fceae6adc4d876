# Line 6 is indented one space less than the key above it: a YAML syntax error.
name: broken
world:
  collision_objects:
    - id: box
     primitives: [{type: 1, dimensions: [0.1, 0.1, 0.1]}]
