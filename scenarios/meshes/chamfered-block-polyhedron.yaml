# yaml-language-server: $schema=../../schemas/scenario.schema.json
# chamfered-block.yaml with its object written as a polyhedron instead of a mesh file: the same
# ten corners (in metres) and seven faces (make_meshes.py lists them), so the same solid. Its
# mass properties follow exactly from the faces (bodies.py), the mesh's from trimesh; the two
# scenarios give the same contacts and the same value (tests/test_meshes.py).
name: chamfered-block-polyhedron
description: The chamfered steel block of chamfered-block.yaml, written as a polyhedron
object:
  polyhedron:
    vertices:
      - [-0.1, -0.05, -0.05]
      - [0.1, -0.05, -0.05]
      - [0.1, 0.05, -0.05]
      - [-0.1, 0.05, -0.05]
      - [-0.1, -0.05, 0.05]
      - [0.06, -0.05, 0.05]
      - [0.06, 0.05, 0.05]
      - [-0.1, 0.05, 0.05]
      - [0.1, -0.05, 0.01]
      - [0.1, 0.05, 0.01]
    faces:
      - [0, 3, 2, 1]
      - [4, 5, 6, 7]
      - [0, 4, 7, 3]
      - [1, 2, 9, 8]
      - [8, 9, 6, 5]
      - [0, 1, 8, 5, 4]
      - [3, 7, 6, 9, 2]
  density: 7850
gravity: [0, 0, -9.8]
friction: 0.3
environment:
  - name: floor
    point: [0, 0, -0.05]
    normal: [0, 0, 1]
  - name: wall
    point: [-0.1, 0, 0]
    normal: [1, 0, 0]
fingers:
  - name: finger
    position: [0.08, 0, 0.03]   # the middle of the chamfer
    mode: force
    normal_force: 100
# The values are this tool's, kept as a regression guard (the earlier measure of reference [10]
# is a little higher, as it must be).
expect:
  - robustness: 117.76
    tolerance: 0.01
  - method: no-static-friction
    robustness: 120.83
    tolerance: 0.01
