# yaml-language-server: $schema=../../schemas/scenario.schema.json
# A triangular prism lying on a floor on one of its rectangular faces, held by nothing: the
# polyhedron is the convex hull of its six corners (faces are found, coplanar triangles
# merged). Its mass properties follow from the vertices; the floor contact is the bottom face
# (four vertices and the centroid). As for the box of Fig. 7(a), the limit is the force that
# slides it: mass x g x friction = 2 x 9.8 x 0.3 = 5.88.
name: prism
description: Triangular prism at rest on a floor, from its vertices
object:
  polyhedron:
    vertices:
      - [-1, -0.5, 0]
      - [-1, 0.5, 0]
      - [-1, 0, 0.8]
      - [1, -0.5, 0]
      - [1, 0.5, 0]
      - [1, 0, 0.8]
  mass: 2
gravity: [0, 0, -9.8]
friction: 0.3
environment:
  - name: floor
    point: [0, 0, 0]
    normal: [0, 0, 1]
expect:
  robustness: 5.88
  tolerance: 0.01
