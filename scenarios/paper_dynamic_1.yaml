# Dynamic obstacle avoidance experiment I (paper section 3.3, figures 7-8, table 4).
#
# From the paper: the geometry of static experiment I with obstacle A moving at
# (-0.05, 0.2, 0.05) m/s from t = 0. Everything else as in paper_static_1.yaml (same choices).
#
# From the paper: base at the origin; spheres A at (0.45, 0.1, 0.4) and B at (0.45, -0.1, 0.4),
# radius 8 cm; target (0.45, 0, 0.4) between them (2 cm from each surface).
# Choices the paper leaves open, and why:
# - start: (161.7, 183.3, 65.2, 230.6, 63.4, -1.3) deg, tool point on A's side at
#   (0.304, 0.321, 0.495), 0.37 m from the target. The paper's Figure 8 and Table 4 have RRT*
#   (planned on the obstacles at t = 0, executed blind) hit A at 1.5 s and IVPF keep 11.8 cm from
#   it, so A's path (+y at 0.2 m/s) must cross the arm's way; from Kinova's home pose (tool at
#   y = -0.26) A moves away and nothing interacts (min d1 30.8 cm for every planner: the first
#   version of this file). Found as dynamic II's start was, by a search (scripts/search-start-pose;
#   its docstring has the commands): random poses on the +y side, each run with the three planners
#   under eq. (11) as printed, kept where RRT* hits A and IVPF arrives without contact; ranked by
#   how many RRT* seeds hit A (OMPL's random numbers are process-wide, so `ivpf-sim paper` gives
#   each plan another part of the stream), then by IVPF's min d1 near 11.8 cm. This pose, the
#   second search's first: RRT* hits A at 0.78-0.94 s for 9 of seeds 1-10 (seed 7 passes), IVPF
#   arrives with min d1 9.7 cm (11.9 cm with the paper set). None of the 240 poses drawn (nor of
#   the 230 of the search under the full-orientation extension) made plain VPF arrive (the paper's
#   VPF arrives at 7.5 s): it stalls in front of B, as in static I. (The pose of the previous
#   version, found under the extension, (166.3, 188.7, 61.1, 232.7, 76.8, 82.4), stalls 3 cm
#   short under eq. (11) as printed: the hand's wide side across the gap, docs/results.md.)
# - hand: the fine model (palm box + a box per finger, fingers closed): the single capsule cannot reach a
#   point 2 cm from two spheres without touching them (docs/kinematics.md).
# - law: eq. (11) as printed (orientation: point_at_target). The target also carries an
#   orientation (the hand's narrow side across the gap), used only by the project's
#   full-orientation extension of eq. (11) (ivpf-sim paper's column "full orient.") and by RRT*'s
#   goal configuration.
# - arrival tolerance 1 cm: with the tool point 1 cm short of the target the palm, 4.5 cm behind
#   the tool point, clears the spheres by about 1 cm, the paper's reported minimum d1.
# - run time 15 s (the paper's runs end within 8 s).
name: paper_dynamic_1
description: Obstacle A of experiment A moving at (-0.05, 0.2, 0.05) m/s (paper experiment C)
robot:
  start_deg: [161.7, 183.3, 65.2, 230.6, 63.4, -1.3]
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
    orientation: point_at_target
  rrt_time: 1.0
  rrt_seed: 1
