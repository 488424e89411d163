# Contact accounting: a sphere thrown at an arm that cannot move (joint speeds capped at 1e-4 deg/s
# ). The contact is the obstacle's doing: counted as "arm stopped or retreating", not static.
name: sphere_at_stopped_arm
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
target:
  position: [0.45, 0.0, 0.4]
obstacles:
  - name: thrown
    type: sphere
    position: [0.21, -0.26, 0.95]
    radius: 0.05
    velocity: [0.0, 0.0, -1.0]
simulation:
  duration: 1.0
planner:
  overrides:
    max_joint_speed_deg: 1e-4
