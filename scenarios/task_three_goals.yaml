# A task of three goals among two spheres, one of them moving: the end-to-end run of a task on the
# bus (issue 30, item 6; `ivpf-sim e2e ... --compare` in tests/firmware/app/e2e_vcan.sh), where
# ivpf-ctl queues the goals over the firmware's command socket. Not from the paper.
# Choices, and why:
# - start: Kinova's home pose (tool point about (0.21, -0.26, 0.51)); the goals lie in front of
#   it, 10-30 cm apart, none moving (a moving goal would need streaming: `ivpf-sim e2e` refuses
#   it). They were chosen with no obstacle near first: each leg arrives in 1.7-1.9 s with no
#   stall (no route plan), so that what differs between the runs is the bus, not a planner's
#   timing.
# - A, radius 5 cm, comes down from (0.50, -0.10, 0.65) to z = 0.25 in 5 s (8 cm/s, then held
#   there: waypoints), through leg 2's way (goal 1 to goal 2) while the arm travels it: leg 2
#   takes 2.64 s instead of 1.68 s, min d1 1.2 cm. The sensor publishes it (e2e-sensor, 30 Hz).
# - B, radius 5 cm, static at (0.45, 0.12, 0.28), beside leg 3's way: min d2 2.5 cm.
# - dwell 0.3 s at goals 1 and 2 (the next leg starts 75 cycles after the arrival).
# - In process (`ivpf-sim run`, full layers): legs 1.904 / 2.640 / 1.572 s, the task 6.72 s,
#   no contact. Shifting A by its motion over +-50 ms (the sensor's clock against the firmware's
#   on the bus) moves leg 2 by at most 36 ms and the task by 44 ms; a 30 ms sensor latency moves
#   the task by 28 ms.
# - run time 9 s (`ivpf-sim e2e` gives the firmware 5 s more to wait for its goals).
name: task_three_goals
description: Three goals in front of the home pose, a sphere coming down through the second leg's way
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
  hand: fine
  fingers: closed
targets:
  - position: [0.40, -0.20, 0.35]
    dwell_s: 0.3
  - position: [0.50, 0.0, 0.35]
    dwell_s: 0.3
  - position: [0.35, 0.15, 0.40]
obstacles:
  - name: A
    type: sphere
    position: [0.50, -0.10, 0.65]
    radius: 0.05
    waypoints:
      - {t: 0.0, position: [0.50, -0.10, 0.65]}
      - {t: 5.0, position: [0.50, -0.10, 0.25]}
  - name: B
    type: sphere
    position: [0.45, 0.12, 0.28]
    radius: 0.05
metrics:
  obstacle_a: A
  obstacle_b: B
simulation:
  duration: 9
  control_rate: 250
  plant_rate: 1000
planner:
  parameters: tuned
