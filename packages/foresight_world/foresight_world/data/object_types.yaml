# The built-in object types: real sizes, and CRAM's grasp table (DESIGN §5). Every scenario has
# them; its own `object_types` entry (the same schema, see object_types.py) adds or replaces types.
object_types:
  milk:    # a 1 l carton
    shape: box
    size: [0.07, 0.07, 0.2]
    mass: 0.5
    color: [0.95, 0.95, 0.98, 1.0]
    grasps: [back, front, left-side, right-side]
    effort: 15
    opening: 0.10
  cup:     # mug-sized
    shape: cylinder
    size: [0.04, 0.1]
    mass: 0.2
    color: [0.2, 0.4, 0.85, 1.0]
    grasps: [back, front, left-side, right-side]
    effort: 50
    opening: 0.10
  cereal:  # a 375 g box
    shape: box
    size: [0.19, 0.07, 0.27]
    mass: 0.4
    color: [0.9, 0.65, 0.1, 1.0]
    grasps: [back, front]
    effort: 20
    opening: 0.10
  bowl:    # a cereal bowl, pinched at its rim
    shape: cylinder
    size: [0.075, 0.06]
    mass: 0.3
    color: [0.85, 0.25, 0.25, 1.0]
    grasps: [{name: top, pregrasp: 0.20}]
    effort: 100
    opening: 0.10
  spoon:
    shape: box
    size: [0.16, 0.03, 0.01]
    mass: 0.05
    color: [0.6, 0.6, 0.65, 1.0]
    grasps: [top]
    effort: 100
    opening: 0.04
