# yaml-language-server: $schema=../../schemas/scenario.schema.json
# Fig. 3 and Fig. 6 of Maeda and Arai: a 2 x 2 x 2 cube at rest in a right-angled
# corner, on a floor (z = -1) and against a wall (x = +1); ten contacts, the vertices
# and centroids of the two touching faces. The paper reports that the earlier measure
# of its reference [10] diverges for friction above 1.0 while its own stays finite
# (Fig. 6; the values are not printed).
name: corner
description: Cube on a right-angled corner (Fig. 3)
object:
  box: [2, 2, 2]
  mass: 1
gravity: [0, 0, -9.8]
friction: 1.5
contacts:
  - name: floor
    face: [[1, 1, -1], [-1, 1, -1], [-1, -1, -1], [1, -1, -1]]
    world_normal: [0, 0, 1]
  - name: wall
    face: [[1, 1, 1], [1, -1, 1], [1, -1, -1], [1, 1, -1]]
    world_normal: [-1, 0, 0]
# Fig. 6: robustness against the friction coefficient, both measures
# (`robustness sweep scenarios/paper/corner.yaml`).
sweep:
  parameters:
    friction: {start: 0, stop: 2, step: 0.1}
  methods: [paper, no-static-friction]
# The paper prints no value for the corner; the values below are this tool's, kept as a
# regression guard (9.8 = tipping about the far floor edge).
expect:
  - method: paper
    status: ok
  - method: no-static-friction
    status: unbounded
  - method: paper
    robustness: 9.8
    tolerance: 0.001
  - method: paper
    set: {friction: 0.8}
    robustness: 6.7029
    tolerance: 0.001
