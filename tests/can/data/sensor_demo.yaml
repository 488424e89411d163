# A scenario for `ivpf-sim sensor` (the format of docs/scenarios.md; the sensor publishes its
# obstacles at simulation.sensor_rate). The arm and the target are there for the format: the
# sensor does not use them.
name: sensor_demo
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
target:
  position: [0.45, 0.0, 0.4]
obstacles:
  - name: ball
    id: 1
    type: sphere
    position: [0.45, 0.30, 0.40]
    velocity: [0.0, -0.05, 0.0]
    radius: 0.06
  - name: bar
    id: 2
    type: capsule
    position: [0.30, -0.20, 0.20]
    radius: 0.04
    half_length: 0.15
    orientation: [0.7071068, 0.7071068, 0.0, 0.0]
  - name: crate
    id: 3
    type: box
    position: [0.0, 0.5, 0.1]
    velocity: [0.02, 0.0, 0.0]
    size: [0.20, 0.10, 0.20]
simulation:
  sensor_rate: 30
