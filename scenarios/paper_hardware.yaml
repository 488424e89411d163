# The paper's actual experiment (section 3.5, figure 11): an iron plate 54 cm high and 42 cm wide
# centred at (0.2, 0, 0.27); the arm crosses it to reach the other side; every joint capped at
# 15 deg/s. The paper reports a minimum arm-plate distance of 2.5 cm.
# Choices the paper leaves open, and why:
# - plate orientation and thickness: 2 mm thick along x (an iron plate), 42 cm along y, 54 cm
#   along z, so that its bottom edge rests on the table (z = 0) and it stands 20 cm in front of
#   the base, between the arm's start and its target.
# - start: Kinova's home pose turned half a revolution on joint 1 (95 deg instead of 275 deg),
#   so the hand starts on the robot's own side, away from the plate (tool point at
#   (-0.214, 0.256, 0.508)).
# - target: (0.45, 0.0, 0.25), behind the plate at mid height: the arm must go over or around it.
# - arrival tolerance 1 cm; run time 40 s (15 deg/s is slow).
name: paper_hardware
description: Crossing an iron plate in front of the robot, joints capped at 15 deg/s (paper experiment E)
robot:
  start_deg: [95, 167.5, 57, 240, 82.5, 75]
  hand: fine
  fingers: closed   # the gripper stays closed (docs/kinematics.md): open fingers cannot pass between the obstacles
target:
  position: [0.45, 0.0, 0.25]
  tolerance: 0.01
obstacles:
  - name: plate
    type: box
    position: [0.2, 0.0, 0.27]
    size: [0.002, 0.42, 0.54]
metrics:
  obstacle_a: plate
simulation:
  duration: 40
  control_rate: 250
  plant_rate: 1000
planner:
  parameters: tuned
  overrides:
    max_joint_speed_deg: 15
  rrt_time: 1.0
  rrt_seed: 1
