# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Fig. 7(c) of Maeda and Arai: the sliding box pushed toward -x by two
# position-controlled fingers at (1, +-0.3, 0), a "stable push".
# The paper reports robustness 0.88.
name: push-two-fingers
description: Two-point push of a sliding box (Fig. 7c)
object:
  box: [2, 2, 1]
  mass: 1
gravity: [0, 0, -9.8]
friction: 0.3
contacts:
  - name: floor
    face: [[1, 1, -0.5], [-1, 1, -0.5], [-1, -1, -0.5], [1, -1, -0.5]]
    world_normal: [0, 0, 1]
    world_sliding: [-1, 0, 0]
  - name: finger-left
    position: [1, 0.3, 0]
    normal: [-1, 0, 0]
    touches: finger
    mode: position
  - name: finger-right
    position: [1, -0.3, 0]
    normal: [-1, 0, 0]
    touches: finger
    mode: position
expect:
  robustness: 0.88
  tolerance: 0.01
