# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The corner of Fig. 3 (scenarios/paper/corner.yaml) from geometry: a 2 x 2 x 2 cube on a
# floor (z = -1) against a wall (x = +1). Each plane touches a face, and each face gives its
# four vertices and its centroid: the same ten contacts as the hand-written file.
name: corner-geometry
description: Cube on a right-angled corner (Fig. 3), contacts from the floor and the wall
object:
  box: [2, 2, 2]
  mass: 1
gravity: [0, 0, -9.8]
friction: 1.5
environment:
  - name: floor
    point: [0, 0, -1]
    normal: [0, 0, 1]
  - name: wall
    point: [1, 0, 0]
    normal: [-1, 0, 0]
expect:
  - method: paper
    status: ok
  - method: no-static-friction
    status: unbounded
