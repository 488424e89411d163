# The cell (docs/scenarios.md, "The cell"): a wall and a post fixed in the cell across the way from
# the tool to the target, and a keep-out zone for the tool beside the way. Nothing is sensed: the
# field sees no obstacle and drives straight at the wall; the safety layer's self damper holds the
# arm off the wall, the post and the zone, and the route planner takes it round.
# The wall and the post from the arm sweep's cell_shapes family (seed 3, scene 4), rounded.
name: cell_wall
description: A wall and a post fixed in the cell across the way, a keep-out zone for the tool beside it
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]   # Kinova's home pose
  hand: fine
  fingers: travel
cell:
  mounting_plane: true
  shapes:
    - {name: wall, type: box, position: [0.29, -0.08, 0.52], size: [0.02, 0.24, 0.20], rpy_deg: [0, 0, 67.6]}
    - {name: post, type: capsule, position: [0.49, -0.16, 0.32], radius: 0.03, half_length: 0.32}
  zones:
    - {name: fixture, position: [0.15, 0.27, 0.45], size: [0.12, 0.12, 0.30], applies_to: tool}
target:
  position: [0.38, 0.15, 0.53]
  tolerance: 0.01
simulation:
  duration: 20
