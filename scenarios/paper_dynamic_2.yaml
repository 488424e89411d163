# Dynamic obstacle avoidance experiment II (paper section 3.4, figures 9-10, table 5).
#
# From the paper: target (0.7, 0, 0.7); a sphere of radius 8 cm starting at (0.4, 0.1, 0.4) and
# moving at (-0.1, 0.1, 0) m/s "towards joint 3".
# Choices the paper leaves open, and why:
# - start: (136, 251, 152, 333, 256, 58) deg, found by a search for a pose whose joint 3 (the
#   elbow, DH frame 2 at (0.28, 0.27, 0.41)) lies on the sphere's path, which the sphere reaches
#   about 1 s after the start: the paper says the sphere moves towards joint 3 and that RRT*
#   hits it at 1.02 s. The tool point starts at (0.67, 0.32, 0.43), 0.42 m from the target.
#   (From Kinova's home pose the sphere, moving at z = 0.4, never comes near joint 3.)
# - hand: fine model, fingers closed; target without orientation (the hand points at the target, eq. 11).
# - obstacle B: none (d2 is not reported for this experiment).
# - arrival tolerance 1 cm; run time 20 s.
name: paper_dynamic_2
description: A sphere moving towards joint 3 while the arm reaches up (paper experiment D)
robot:
  start_deg: [136, 251, 152, 333, 256, 58]
  hand: fine
  fingers: closed   # the gripper stays closed (docs/kinematics.md): open fingers cannot pass between the obstacles
target:
  position: [0.7, 0.0, 0.7]
  tolerance: 0.01
obstacles:
  - name: A
    type: sphere
    position: [0.4, 0.1, 0.4]
    radius: 0.08
    velocity: [-0.1, 0.1, 0.0]
metrics:
  obstacle_a: A
simulation:
  duration: 20
  control_rate: 250
  plant_rate: 1000
planner:
  parameters: tuned
  rrt_time: 1.0
  rrt_seed: 1
