# The start puts link 2 inside the post: loading works, planning must refuse
# with a clear error that names the link and the obstacle.
name: 2r_start_in_collision
robot:
  urdf: ../../../robots/planar_2r.urdf
obstacles:
  - {name: post, type: cylinder, radius: 0.2, length: 1.0, pose: {xyz: [1.5, 0.0, 0.0]}}
queries:
  - name: bad_start
    start: [0.0, 0.0]
    goal: [1.5, 0.0]
expect: {error: "link 'link2' hits obstacle 'post'"}
