# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Fig. 7(c) (scenarios/paper/push-two-fingers.yaml) from geometry: the sliding box pushed toward
# -x by two position-controlled fingers at (1, +-0.3, 0) on the face x = +1, a "stable push";
# the same 0.882 as the hand-written file.
name: push-two-fingers-geometry
description: Two-point push of a sliding box (Fig. 7c), contacts from the floor and the fingers
object:
  box: [2, 2, 1]
  mass: 1
gravity: [0, 0, -9.8]
friction: 0.3
environment:
  - name: floor
    point: [0, 0, -0.5]
    normal: [0, 0, 1]
    world_sliding: [-1, 0, 0]
fingers:
  - name: finger-left
    position: [1, 0.3, 0]
    mode: position
  - name: finger-right
    position: [1, -0.3, 0]
    mode: position
expect:
  robustness: 0.88
  tolerance: 0.01
