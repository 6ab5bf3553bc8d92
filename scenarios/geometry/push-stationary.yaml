# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Fig. 7(a) (scenarios/paper/push-stationary.yaml) from geometry: the 2 x 2 x 1 box at rest on a
# floor (z = -0.5). The floor touches the bottom face, which gives its four vertices and its
# centroid: the five contacts of the hand-written file, and the same 2.94 (= 1 x 9.8 x 0.3).
name: push-stationary-geometry
description: Box at rest on a floor (Fig. 7a), contacts from the floor
object:
  box: [2, 2, 1]
  mass: 1
gravity: [0, 0, -9.8]
friction: 0.3
environment:
  - name: floor
    point: [0, 0, -0.5]
    normal: [0, 0, 1]
expect:
  robustness: 2.94
  tolerance: 0.01
