can: vcan0
rate_hz: 250
rt: false
hand: fine
target:
  position: [0.2, -0.45, 0.35]
  tolerance: 0.01
watchdog:
  sensor_timeout_s: 0.2
  feedback_missing_cycles: 3
  require_sensor: true
envelope:
  enabled: true
  workspace_radius: 0.9
ivpf:
  parameter_set: tuned
  zeta: 0.5
telemetry:
  csv: /tmp/fw.csv
  every: 10
