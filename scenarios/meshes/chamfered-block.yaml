# yaml-language-server: $schema=../../schemas/scenario.schema.json
# A steel block from a mesh file (chamfered-block.obj, written by make_meshes.py): 200 x 100 x
# 100 mm with its top edge at +x chamfered by 40 mm, in millimetres, so scale 0.001. It stands
# on a floor against a wall at x = -0.1 and a finger in force mode presses on the chamfer, into
# the corner. The block is convex, so the convex hull that touches the planes and the finger is
# the mesh itself and chamfered-block-polyhedron.yaml is the same solid written as a polyhedron:
# both give the same mass properties, the same contacts (the floor and the wall each touch a
# face: four vertices and the centroid; the finger takes the chamfer's normal) and the same value.
name: chamfered-block
description: A chamfered steel block from an OBJ mesh, on a floor against a wall, pressed into the corner by a finger
object:
  mesh:
    file: chamfered-block.obj
    scale: 0.001              # the file is in millimetres
  density: 7850               # steel, kg/m^3: the mesh is watertight, so mass, centre of mass and inertia follow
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
