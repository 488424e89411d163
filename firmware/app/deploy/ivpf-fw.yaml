# /etc/ivpf/ivpf-fw.yaml: the configuration of ivpf-fw.service (every key: docs/firmware.md).
# A dpkg conffile: an upgrade keeps your changes (and asks when the packaged file changed too).
# After a change: systemctl restart ivpf-fw
#
# The CAN interface of the drives and the obstacle sensor. ivpf-fw.service requires
# ivpf-can@can0.service: for another interface change both (systemctl edit ivpf-fw, docs/deploy.md).
can: can0
rate_hz: 250              # must match master.sync_period in /etc/ivpf/bus.yml (4000 us)
rt: true                  # SCHED_FIFO + mlockall (the service grants CAP_SYS_NICE and CAP_IPC_LOCK)
rt_priority: 80
duration_s: 0             # run until stopped
exit_on_arrival: false
hand: fine
# Where the end effector goes after start-up. Set this for your cell before enabling the service.
target: {position: [0.45, 0.0, 0.4], orientation: [0.70710678, 0, 0.70710678, 0], tolerance: 0.01}
# A drive found in Fault at start-up: `communication` resets only the faults this controller's own
# absence causes (lost heartbeat 0x8130, RPDO timeout 0x8250, ...: a restart after a crash or a
# watchdog kill), and refuses to start naming any other (over-current, temperature, following
# error: an operator looks first, then `systemctl kill -s USR1` or `all` here); `none` resets nothing.
startup_fault_reset: communication
# The operator's command socket (docs/operate.md: goals, status, events; `ivpf-ctl`): mode 0660,
# group ivpf (add an operator with `adduser NAME ivpf`). The target above is the first goal.
command_socket: {path: /run/ivpf/ivpf-fw.sock, group: ivpf}
ivpf:
  parameter_set: tuned
watchdog:
  require_sensor: true    # no obstacle sensor on the bus: refuse to start
