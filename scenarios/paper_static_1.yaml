# Static obstacle avoidance experiment I (paper section 3.1, figures 3-4, table 2).
#
# From the paper: base at the origin; spheres A at (0.45, 0.1, 0.4) and B at (0.45, -0.1, 0.4),
# radius 8 cm; target (0.45, 0, 0.4) between them (2 cm from each surface).
# Choices the paper leaves open, and why:
# - start: Kinova's home pose (275, 167.5, 57, 240, 82.5, 75) deg, the pose every JACO2 session
#   starts from, with the wrist rolled a quarter turn (q6 75 -> 165 deg); its tool point is at
#   (0.214, -0.256, 0.508), about 0.36 m from the target. Why the roll: eq. (11) as printed
#   turns the approach axis onto the target and leaves the roll about it where the start put it.
#   From the home pose's roll the palm's wide side (10.86 cm) lies across the 4 cm gap and the
#   hand stalls 4.7 cm short (field alone; docs/results.md, "Eq. (11) as printed"); rolled a
#   quarter turn its narrow side (6.3 cm) faces the gap and it arrives.
# - hand: the fine model (palm box + a box per finger, fingers closed): the single capsule cannot reach a
#   point 2 cm from two spheres without touching them (docs/kinematics.md).
# - law: eq. (11) as printed (orientation: point_at_target). The target also carries an
#   orientation (the hand's narrow side across the gap), used only by the project's
#   full-orientation extension of eq. (11) (ivpf-sim paper's column "full orient.") and by RRT*'s
#   goal configuration.
# - arrival tolerance 1 cm: with the tool point 1 cm short of the target the palm, 4.5 cm behind
#   the tool point, clears the spheres by about 1 cm, the paper's reported minimum d1.
# - run time 15 s (the paper's runs end within 8 s).
name: paper_static_1
description: Two static spheres, target between them (paper experiment A)
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 165]
  hand: fine
  fingers: closed   # the gripper stays closed (docs/kinematics.md): open fingers cannot pass between the obstacles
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
    orientation: point_at_target
  rrt_time: 1.0
  rrt_seed: 1
