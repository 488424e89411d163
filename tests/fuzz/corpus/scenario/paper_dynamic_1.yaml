# Dynamic obstacle avoidance experiment I (paper section 3.3, figures 7-8, table 4).
#
# From the paper: the geometry of static experiment I with obstacle A moving at
# (-0.05, 0.2, 0.05) m/s from t = 0. Everything else as in paper_static_1.yaml (same choices).
#
# From the paper: base at the origin; spheres A at (0.45, 0.1, 0.4) and B at (0.45, -0.1, 0.4),
# radius 8 cm; target (0.45, 0, 0.4) between them (2 cm from each surface).
# Choices the paper leaves open, and why:
# - start: Kinova's home pose (275, 167.5, 57, 240, 82.5, 75) deg, the pose every JACO2 session
#   starts from; its tool point is at (0.214, -0.256, 0.508), about 0.36 m from the target.
# - hand: the fine model (palm box + two finger capsules): the 6 cm single capsule cannot reach a
#   point 2 cm from two spheres without touching them (docs/kinematics.md).
# - target orientation: the paper gives a point; the hand must face the gap with its narrow side,
#   so the target carries an orientation (the IVPF's full-orientation mode of eq. 11).
# - arrival tolerance 1 cm: with the tool point 1 cm short of the target the palm, 4.5 cm behind
#   the tool point, clears the spheres by about 1 cm, the paper's reported minimum d1.
# - run time 15 s (the paper's runs end within 8 s).
name: paper_dynamic_1
description: Obstacle A of experiment A moving at (-0.05, 0.2, 0.05) m/s (paper experiment C)
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
  hand: fine
target:
  position: [0.45, 0.0, 0.4]
  # Approach horizontally along +x with the hand's narrow side (+-3.15 cm, y6) across the gap
  # between the spheres and the fingers spread vertically: R = Ry(90 deg).
  orientation: [0.7071067811865476, 0.0, 0.7071067811865476, 0.0]
  tolerance: 0.01
obstacles:
  - name: A
    type: sphere
    position: [0.45, 0.1, 0.4]
    radius: 0.08
    velocity: [-0.05, 0.2, 0.05]
  - name: B
    type: sphere
    position: [0.45, -0.1, 0.4]
    radius: 0.08
metrics:
  obstacle_a: A
  obstacle_b: B
simulation:
  duration: 15
  control_rate: 250
  plant_rate: 1000
planner:
  parameters: tuned
  overrides:
    orientation: full
  rrt_time: 1.0
  rrt_seed: 1
