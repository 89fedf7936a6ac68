# A held-out kitchen: written after the breakfast and island kitchens had been tuned on, and used by
# no tuning. A narrow galley: a long counter along the back wall and a low sideboard along the front
# wall leave a 1.3 m aisle, so base poses are tight on both sides; the breakfast goes to a small
# table at the far end of the aisle.
name: galley_kitchen
description: A galley kitchen with a long back counter, a sideboard opposite and a small table at the far end.
seed: 23
map: {x: [0.0, 6.0], y: [0.0, 2.8]}
robot:
  pose: {xy: [1.0, 1.3], yaw: 0.0}
  torso: 0.2
furniture:
  - {name: wall-back, size: [6.2, 0.1, 2.0], position: [3.0, 2.85, 1.0], color: [0.9, 0.9, 0.86, 1]}
  - {name: wall-front, size: [6.2, 0.1, 2.0], position: [3.0, -0.05, 1.0], color: [0.9, 0.9, 0.86, 1]}
  - {name: wall-end, size: [0.1, 3.0, 2.0], position: [6.05, 1.4, 1.0], color: [0.9, 0.9, 0.86, 1]}
  - {name: counter, size: [2.6, 0.6, 0.9], position: [2.3, 2.5, 0.45], color: [0.7, 0.66, 0.58, 1]}
  - {name: tall-cabinet, size: [0.6, 0.6, 2.0], position: [0.7, 2.5, 1.0], color: [0.62, 0.58, 0.5, 1]}
  - {name: sideboard, size: [2.0, 0.45, 0.8], position: [2.6, 0.225, 0.4], color: [0.5, 0.42, 0.34, 1]}
  - {name: table, size: [0.7, 0.9, 0.74], position: [5.3, 1.6, 0.37], color: [0.55, 0.38, 0.22, 1]}
locations:
  counter: {furniture: counter, x: [1.05, 3.55], y: [2.25, 2.75]}
  sideboard: {furniture: sideboard, x: [1.65, 3.55], y: [0.05, 0.4]}
  table: {furniture: table, x: [4.98, 5.62], y: [1.18, 2.02]}
objects:
  - {name: milk-1, type: milk, location: counter, xy: [1.3, 2.4], yaw: -1.5708}
  - {name: cup-1, type: cup, location: counter, xy: [1.8, 2.35], yaw: 0.0}
  - {name: cereal-1, type: cereal, location: counter, xy: [2.3, 2.45], yaw: 1.5708}
  - {name: bowl-1, type: bowl, location: counter, xy: [2.8, 2.38], yaw: 0.0}
  - {name: spoon-1, type: spoon, location: counter, xy: [3.3, 2.35], yaw: 0.3}
targets:
  milk-1: {location: table, xy: [5.05, 1.35], yaw: 3.1416}
  cup-1: {location: table, xy: [5.07, 1.62], yaw: 0.0}
  cereal-1: {location: table, xy: [5.05, 1.9], yaw: 3.1416}
  bowl-1: {location: table, xy: [5.3, 1.3], yaw: 0.0}
  spoon-1: {location: table, xy: [5.3, 1.95], yaw: 1.5708}
