# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Fig. 8 and Fig. 9 of Maeda and Arai: a 1 x 1 x 2 cuboid tumbled about its bottom
# edge (y = +1/2, z = -1), tilted by angle_deg so that its top moves toward +y.
# Two fingers pinch it at (+-1/2, 0, 3/4): position mode at x = +1/2, force mode with
# a commanded normal force of 10 at x = -1/2. The paper reports robustness highest
# around 20 degrees (Fig. 9; the values are not printed). Friction is not stated in
# the paper; 0.3 as in its other examples.
name: tumbling
description: Tumbling a cuboid about its edge (Fig. 8)
object:
  box: [1, 1, 2]
  mass: 1
  pose:
    axis: [-1, 0, 0]
    angle_deg: 20
gravity: [0, 0, -9.8]
friction: 0.3
contacts:
  - name: edge
    line: [[-0.5, 0.5, -1], [0.5, 0.5, -1]]
    world_normal: [0, 0, 1]
  - name: finger-position
    position: [0.5, 0, 0.75]
    normal: [-1, 0, 0]
    touches: finger
    mode: position
  - name: finger-force
    position: [-0.5, 0, 0.75]
    normal: [1, 0, 0]
    touches: finger
    mode: force
    normal_force: 10
# Fig. 9: robustness against the tilt angle (`robustness sweep scenarios/paper/tumbling.yaml`).
sweep:
  parameters:
    object.pose.angle_deg: {start: 0, stop: 40, step: 2}
  methods: [paper]
# The paper prints no value for the tumbling; the values below are this tool's, kept as a
# regression guard (the curve peaks between 20 and 24 degrees).
expect:
  - status: ok
  - robustness: 7.1552
    tolerance: 0.001
  - set: {object.pose.angle_deg: 24}
    at_least: 7.1552
