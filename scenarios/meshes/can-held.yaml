# yaml-language-server: $schema=../../schemas/scenario.schema.json
# A soda can from a mesh file (can24.obj, written by make_meshes.py: radius 40 mm, height 120 mm,
# 24 sides) standing on a table, held at rest by two position fingers 20 mm above the table: one
# at the side facing -x, one at the hull vertex 30 degrees from it. The table touches the bottom
# cap: 24 corners and the centroid, so 27 contacts in all. can48.obj gives 51
# (--set object.mesh.file=can48.obj).
name: can-held
description: A can from a mesh standing on a table, held by two position fingers
object:
  mesh:
    file: can24.obj
  mass: 0.35
  pose:
    translation: [0, 0, 0.06]
gravity: [0, 0, -9.81]
friction: 0.4
environment:
  - name: table
    point: [0, 0, 0]
    normal: [0, 0, 1]
fingers:
  - name: left
    position: [-0.04, 0.0, 0.02]
    normal: [1, 0, 0]
    mode: position
    friction: 0.8
  - name: right
    position: [-0.0346410161513775, 0.02, 0.02]
    normal: [0.866, -0.5, 0]
    mode: position
    friction: 0.8
