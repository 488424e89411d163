# Static obstacle avoidance experiment II (paper section 3.2, figures 5-6, table 3).
#
# From the paper: a wall at (0.36, 0, 0.4), 36 cm x 1 cm x 36 cm; target (0.4, -0.15, 0.4); a
# static sphere A near the target at (0.4, -0.3, 0.4).
# Choices the paper leaves open, and why:
# - wall orientation: 1 cm thick along x, 36 cm along y and z, so that it stands between the
#   robot (base at the origin) and the target 4 cm behind it; any other orientation leaves the
#   straight path from the start to the target free and the experiment would test nothing.
# - sphere A radius: not given for this experiment; 8 cm as every other sphere of the paper. It
#   sits just past the wall's -y edge (at y = -0.18), closing the short way around that side.
# - obstacle B: none in this experiment; d2 is the distance to the wall.
# - start: Kinova's home pose, tool point at (0.214, -0.256, 0.508), in front of the wall.
# - hand: fine model; the target carries an orientation (see target below), reached with the
#   full-orientation mode of eq. (11).
# - arrival tolerance 1 cm; run time 20 s.
name: paper_static_2
description: A wall between the arm and the target, a sphere beside the target (paper experiment B)
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
  hand: fine
target:
  position: [0.4, -0.15, 0.4]
  # Hand pointing down (-z) with its narrow side (+-3.15 cm, y6) towards the wall: the target is
  # only 3.5 cm behind the wall's back face, where the hand's wide side (+-5.43 cm) cannot go.
  orientation: [0.0, 0.7071067811865476, 0.7071067811865476, 0.0]
  tolerance: 0.01
obstacles:
  - name: A
    type: sphere
    position: [0.4, -0.3, 0.4]
    radius: 0.08
  - name: wall
    type: box
    position: [0.36, 0.0, 0.4]
    size: [0.01, 0.36, 0.36]
metrics:
  obstacle_a: A
  obstacle_b: wall
simulation:
  duration: 20
  control_rate: 250
  plant_rate: 1000
planner:
  parameters: tuned
  overrides:
    orientation: full
  rrt_time: 1.0
  rrt_seed: 1
