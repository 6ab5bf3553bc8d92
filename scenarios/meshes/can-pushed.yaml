# yaml-language-server: $schema=../../schemas/scenario.schema.json
# The can of can-held.yaml (can24.obj: radius 40 mm, height 120 mm, 24 sides) on a table that
# slides under it (world_sliding: the can moves along +x relative to the table), pushed from
# behind by a position finger at the side facing -x and a force finger (0.5 N) at the hull
# vertex 30 degrees from it. There is no equilibrium: the table's kinetic friction ties the moment
# about z to the distribution of the normal forces, and the fingers cannot cancel it together
# with the force along y; the can would also turn about its axis. robustness run says so, and
# what friction the force finger would need.
name: can-pushed
description: A can from a mesh on a sliding table, pushed by a position and a force finger (no equilibrium)
object:
  mesh:
    file: can24.obj
  mass: 0.35
  pose:
    translation: [0, 0, 0.06]
gravity: [0, 0, -9.81]
friction: 0.4
environment:
  - name: table
    point: [0, 0, 0]
    normal: [0, 0, 1]
    world_sliding: [1, 0, 0]
fingers:
  - name: push
    position: [-0.04, 0.0, 0.02]
    normal: [1, 0, 0]
    mode: position
    friction: 0.8
  - name: press
    position: [-0.0346410161513775, 0.02, 0.02]
    normal: [0.866, -0.5, 0]
    mode: force
    normal_force: 0.5
    friction: 0.8
expect:
  status: no-equilibrium
