# The breakfast kitchen with a jam jar: a new object type defined only here, in `object_types`.
# Its grasps, effort and opening are derived from its shape (object_types.py); nothing else changes.
name: breakfast_jam
description: The breakfast kitchen with a jam jar on the counter. Counter with a sink area and a tall fridge along the back wall, a table against the left wall.
seed: 7
map: {x: [0.0, 4.0], y: [0.0, 4.0]}
robot:
  pose: {xy: [2.2, 1.6], yaw: 1.5708}
  torso: 0.15
furniture:
  # walls
  - {name: wall-back, size: [4.2, 0.1, 2.0], position: [2.0, 4.05, 1.0], color: [0.92, 0.92, 0.88, 1]}
  - {name: wall-left, size: [0.1, 4.2, 2.0], position: [-0.05, 2.0, 1.0], color: [0.92, 0.92, 0.88, 1]}
  # counter (worktop 0.9 m) and the sink area next to it
  - {name: counter, size: [1.8, 0.6, 0.9], position: [0.9, 3.7, 0.45], color: [0.78, 0.72, 0.62, 1]}
  - {name: sink-cabinet, size: [0.8, 0.6, 0.75], position: [2.2, 3.7, 0.375], color: [0.78, 0.72, 0.62, 1]}
  - {name: sink-rim-front, size: [0.8, 0.1, 0.15], position: [2.2, 3.45, 0.825], color: [0.7, 0.7, 0.72, 1]}
  - {name: sink-rim-back, size: [0.8, 0.1, 0.15], position: [2.2, 3.95, 0.825], color: [0.7, 0.7, 0.72, 1]}
  - {name: sink-rim-right, size: [0.1, 0.4, 0.15], position: [2.55, 3.7, 0.825], color: [0.7, 0.7, 0.72, 1]}
  - {name: sink-rim-left, size: [0.1, 0.4, 0.15], position: [1.85, 3.7, 0.825], color: [0.7, 0.7, 0.72, 1]}
  - {name: fridge, size: [0.7, 0.7, 1.8], position: [2.95, 3.65, 0.9], color: [0.85, 0.87, 0.9, 1]}
  # the kitchen table (top 0.74 m) against the left wall
  - {name: table, size: [0.8, 1.2, 0.74], position: [0.4, 1.6, 0.37], color: [0.55, 0.38, 0.22, 1]}
locations:
  counter: {furniture: counter, x: [0.05, 1.75], y: [3.45, 3.95]}
  sink-area: {furniture: sink-rim-front, x: [1.82, 2.58], y: [3.41, 3.49]}
  # Only the outer band of the table top: the table stands against the left wall, so poses
  # deeper than x 0.3 are rarely reachable from a free base pose (random delivery targets there,
  # after the constant target failed or was taken by another object, made the bowl undeliverable).
  table: {furniture: table, x: [0.3, 0.75], y: [1.05, 2.15]}
object_types:
  jam: {shape: cylinder, size: [0.035, 0.09], mass: 0.3, color: [0.6, 0.1, 0.2]}
objects:
  - {name: milk-1, type: milk, location: counter, xy: [0.25, 3.6], yaw: -1.5708}
  - {name: cup-1, type: cup, location: counter, xy: [0.72, 3.52], yaw: 0.0}
  - {name: cereal-1, type: cereal, location: counter, xy: [1.05, 3.62], yaw: 1.5708}
  - {name: bowl-1, type: bowl, location: counter, xy: [1.4, 3.56], yaw: -1.5708}
  - {name: spoon-1, type: spoon, location: counter, xy: [1.66, 3.52], yaw: 0.4}
  - {name: jam-1, type: jam, location: counter, xy: [0.5, 3.52], yaw: 0.0}
targets:
  milk-1: {location: table, xy: [0.6, 1.3], yaw: 3.1416}
  cup-1: {location: table, xy: [0.62, 1.55], yaw: 0.0}
  cereal-1: {location: table, xy: [0.55, 1.95], yaw: 3.1416}
  bowl-1: {location: table, xy: [0.62, 1.76], yaw: 0.0}
  spoon-1: {location: table, xy: [0.64, 1.42], yaw: 0.0}
  jam-1: {location: table, xy: [0.6, 1.13], yaw: 0.0}
