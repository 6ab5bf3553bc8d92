# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Fig. 7(a) of Maeda and Arai: a 2 x 2 x 1 box at rest on a plane, no fingers.
# The paper reports robustness 2.94 (= 1 x 9.8 x 0.3, the force that slides the box).
name: push-stationary
description: Box at rest on a floor (Fig. 7a)
object:
  box: [2, 2, 1]
  mass: 1
gravity: [0, 0, -9.8]
friction: 0.3
contacts:
  - name: floor
    face: [[1, 1, -0.5], [-1, 1, -0.5], [-1, -1, -0.5], [1, -1, -0.5]]
    world_normal: [0, 0, 1]
expect:
  robustness: 2.94
  tolerance: 0.01
