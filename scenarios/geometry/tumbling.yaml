# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The tumbling of Fig. 8 (scenarios/paper/tumbling.yaml) from geometry: the 1 x 1 x 2 cuboid
# tilted by angle_deg about its bottom edge at y = +1/2, z = -1 (the top moves toward +y).
# Tilted, the floor touches only that edge, which gives the three contacts of the paper;
# the floor's normal and gravity turn with the tilt by themselves, so
#   robustness run scenarios/geometry/tumbling.yaml --set object.pose.angle_deg=10
# needs no other change. At angle_deg 0 the whole bottom face touches (five contacts).
name: tumbling-geometry
description: Tumbling a cuboid about its edge (Fig. 8), contacts from the floor and two fingers
object:
  box: [1, 1, 2]
  mass: 1
  pose:
    axis: [-1, 0, 0]
    angle_deg: 20
    about: [0, 0.5, -1]
gravity: [0, 0, -9.8]
friction: 0.3
environment:
  - name: edge
    point: [0, 0, -1]
    normal: [0, 0, 1]
fingers:
  - name: finger-position
    position: [0.5, 0, 0.75]
    mode: position
  - name: finger-force
    position: [-0.5, 0, 0.75]
    mode: force
    normal_force: 10
expect:
  status: ok
