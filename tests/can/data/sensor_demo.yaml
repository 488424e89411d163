# Minimal obstacle scenario for `ivpf-sim sensor` (format: sim_host/include/sim/obstacle_scenario.hpp).
rate_hz: 30
obstacles:
  - id: 1
    type: sphere
    position: [0.45, 0.30, 0.40]
    velocity: [0.0, -0.05, 0.0]
    size: [0.06]
  - id: 2
    type: capsule
    position: [0.30, -0.20, 0.20]
    size: [0.04, 0.15]
    orientation: [0.7071068, 0.7071068, 0.0, 0.0]
  - id: 3
    type: box
    position: [0.0, 0.5, 0.1]
    velocity: [0.02, 0.0, 0.0]
    size: [0.10, 0.05, 0.10]
