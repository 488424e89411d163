# The arm's bus, ros2_canopen bus.yml style: what ivpf-fw does without --bus.
options:
  dcf_path: ../eds
master:
  node_id: 127            # 0x7F: the master's heartbeat is 0x77F
  bitrate: 1000000        # bit/s, CiA 301 rates only; must be the interface's (checked over netlink)
  sensor_rate: 30         # Hz, obstacle lists on this bus (0: the sensor is elsewhere)
  sensor_obstacles: 16    # the most obstacles per list (counted as boxes in the load check)
  sync_period: 4000       # us: 250 Hz
  heartbeat_producer: 50  # ms
defaults:
  dcf: ivpf_cia402_drive.eds
  mode: auto                     # csv, csp, ip or pv: the first the drive's EDS (0x6502) has
  velocity_feedback: 0x2100      # the shipped EDS's 16-bit velocity in TPDO1 (default 0x606C in TPDO2)
  heartbeat_producer: 100        # ms, written to 0x1017
  heartbeat_consumer: 150        # ms, written to 0x1016:1 (the drive watches the master)
  heartbeat_timeout: 300         # ms, the master watches the drive
  sdo_timeout: 50                # ms
  quick_stop_option: 2           # 0x605A: quick-stop ramp, then switch on disabled
  abort_connection_option: 1     # 0x6007: fault on a lost connection
  error_behaviour: 0             # 0x1029:1: pre-operational on a communication error
  units: configure               # write the factor group below (read: convert with the drive's own)
  encoder_increments: 65536      # 0x608F:1 per 0x608F:2 motor revolutions
  encoder_motor_revolutions: 1
  gear_motor_revolutions: 100    # 0x6091:1 motor revolutions per 0x6091:2 joint revolutions
  gear_shaft_revolutions: 1
  si_unit_velocity: 0xFA100300   # 0x60A9: 10^-6 rad/s (0x2100 in 10^-4 rad/s)
nodes:
  joint_1: {node_id: 1}
  joint_2: {node_id: 2}
  joint_3: {node_id: 3}
  joint_4: {node_id: 4}
  joint_5: {node_id: 5}
  joint_6: {node_id: 6}
