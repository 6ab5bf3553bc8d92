# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Fig. 7(b) (scenarios/paper/push-one-finger.yaml) from geometry: the box of Fig. 7(a) slides
# toward -x on the floor (world_sliding: every floor contact in actual sliding), pushed by one
# position-controlled finger at (1, 0, 0), whose normal is that of the face x = +1. Robustness 0:
# an infinitesimal disturbance turns the box about the finger.
name: push-one-finger-geometry
description: One-point push of a sliding box (Fig. 7b), contacts from the floor and the finger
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
  - name: finger
    position: [1, 0, 0]
    mode: position
expect:
  robustness: 0
  tolerance: 0.01
