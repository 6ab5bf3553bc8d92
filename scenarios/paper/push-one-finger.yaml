# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Fig. 7(b) of Maeda and Arai: the box of Fig. 7(a) pushed toward -x by one
# position-controlled finger at (1, 0, 0); the box slides on the floor.
# The paper reports robustness 0: an infinitesimal disturbance changes the motion.
name: push-one-finger
description: One-point push of a sliding box (Fig. 7b)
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
  - name: finger
    position: [1, 0, 0]
    normal: [-1, 0, 0]
    touches: finger
    mode: position
expect:
  robustness: 0
  tolerance: 0.01
