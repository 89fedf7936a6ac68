# A second kitchen, to show that a new layout needs no code: a counter along the right wall,
# a stove block beside it and a free-standing island where the breakfast is laid out.
name: island_kitchen
description: Counter and stove along the right wall, a kitchen island in the middle of the room.
seed: 11
map: {x: [0.0, 5.0], y: [0.0, 4.0]}
robot:
  pose: {xy: [1.2, 1.0], yaw: 0.0}
  torso: 0.2
furniture:
  - {name: wall-right, size: [0.1, 4.2, 2.0], position: [5.05, 2.0, 1.0], color: [0.9, 0.9, 0.93, 1]}
  - {name: wall-front, size: [5.2, 0.1, 2.0], position: [2.5, -0.05, 1.0], color: [0.9, 0.9, 0.93, 1]}
  - {name: counter, size: [0.6, 1.6, 0.88], position: [4.7, 2.6, 0.44], color: [0.35, 0.45, 0.55, 1]}
  - {name: stove, size: [0.6, 0.8, 0.88], position: [4.7, 1.4, 0.44], color: [0.25, 0.25, 0.27, 1]}
  - {name: shelf, size: [0.6, 0.4, 1.6], position: [4.7, 3.75, 0.8], color: [0.6, 0.45, 0.3, 1]}
  - {name: island, size: [1.0, 0.9, 0.9], position: [2.2, 2.2, 0.45], color: [0.8, 0.8, 0.78, 1]}
locations:
  counter: {furniture: counter, x: [4.45, 4.95], y: [1.85, 3.35]}
  island: {furniture: island, x: [1.75, 2.65], y: [1.8, 2.6]}
objects:
  - {name: milk-1, type: milk, location: counter, xy: [4.52, 3.28], yaw: 3.1416}
  - {name: cup-1, type: cup, location: counter, xy: [4.5, 2.95], yaw: 1.5708}
  - {name: cereal-1, type: cereal, location: counter, xy: [4.58, 2.6], yaw: 0.0}
  - {name: bowl-1, type: bowl, location: counter, xy: [4.5, 2.25], yaw: 0.0}
  - {name: spoon-1, type: spoon, location: counter, xy: [4.52, 1.95], yaw: 1.2}
targets:
  milk-1: {location: island, xy: [2.55, 2.5], yaw: 0.0}
  cup-1: {location: island, xy: [2.55, 2.2], yaw: 3.1416}
  cereal-1: {location: island, xy: [2.2, 2.5], yaw: -1.5708}
  bowl-1: {location: island, xy: [2.5, 1.92], yaw: 0.0}
  spoon-1: {location: island, xy: [2.25, 1.88], yaw: 0.0}
