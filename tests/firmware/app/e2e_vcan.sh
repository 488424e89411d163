#!/bin/sh
# ivpf-sim e2e on two short paper scenarios against a live vcan0, compared with the in-process
# simulation (docs/firmware.md). Run by tests/can/vcan_runner.sh: natively the programs come from
# IVPF_E2E_BIN and the scenarios from IVPF_E2E_SCENARIOS; in the VM everything sits next to this
# script in /tests.
here=$(dirname "$0")
bin=${IVPF_E2E_BIN:-$here}
scenarios=${IVPF_E2E_SCENARIOS:-$here}
# In the VM (TCG, no KVM) every process runs time_scale times slower in wall time and the runs
# run to arrival (the firmware's exit_on_arrival) or to IVPF_E2E_DURATION seconds of scenario time
# (0: the scenario's own duration): dynamic I and II both arrive (static I does not with the real hand,
# docs/results.md), so the compare checks
# arrival, time and clearances of the whole run against the in-process run of the same cycle.
if [ -n "${IVPF_E2E_BIN:-}" ]; then scale=${IVPF_E2E_TIME_SCALE:-1}; else scale=${IVPF_E2E_TIME_SCALE:-10}; fi
duration=${IVPF_E2E_DURATION:-0}
# The overrun watchdog in the VM: TCG on a shared host stalls the guest for up to ~300 ms (7
# periods) when the host is loaded, which is the emulation, not the program; the watchdog's own
# behaviour is tested in test_firmware_cycle. Natively the firmware's defaults (4 periods, 3 in a row).
if [ -n "${IVPF_E2E_BIN:-}" ]; then gap=${IVPF_E2E_GAP_PERIODS:-4}; overruns=3; else gap=${IVPF_E2E_GAP_PERIODS:-12}; overruns=6; fi
# The feedback watchdog in the VM: at least 6 missed cycles (240 ms of wall time at time_scale 10),
# natively the firmware's 3. The guest's probe below can only raise it; a loaded CI host stalled a
# guest for longer than twice the probe's worst once (a false "drive feedback missing" in dynamic
# II, 98 s of wall time, beside a sanitizer build and clang-tidy). The watchdog itself is tested in
# test_firmware_cycle.
if [ -n "${IVPF_E2E_BIN:-}" ]; then missing=3; else missing=6; fi
# In the VM the tolerances come from the guest's own lateness: `ivpf-sim lateness` sleeps to
# absolute deadlines at the run's wall period (4 ms x time_scale) for 5 s and reports how late it
# woke. A process the guest stalls for L misses ceil(L / P) cycles of wall period P (the drives'
# TPDOs, or the firmware's own deadlines, which it then runs late one after the other), so the
# feedback watchdog, the overrun streak and the longest gap tolerate ceil(2 L_max / P) + 1 cycles
# (twice the longest stall measured), never fewer than the VM's defaults above. Natively the
# firmware's defaults hold. The measured stall and the tolerances are printed.
if [ -z "${IVPF_E2E_BIN:-}" ]; then
  period_us=$((4000 * scale))
  probe=$("$bin/ivpf-sim" lateness --period-ms "$((period_us / 1000))" --seconds 5)
  echo "e2e_vcan: guest $probe"
  late_max=$(echo "$probe" | sed -n 's/.* max \([0-9]*\) us.*/\1/p')
  n=$(awk -v l="${late_max:-0}" -v p="$period_us" 'BEGIN{n = int((2 * l + p - 1) / p) + 1; print n}')
  [ "$n" -gt 100 ] && n=100  # the feedback watchdog's largest setting
  [ "$n" -gt "$missing" ] && missing=$n
  [ "$n" -gt "$overruns" ] && overruns=$n
  [ "$n" -gt "${gap%.*}" ] && gap=$n
  echo "e2e_vcan: watchdog tolerances from the guest's lateness (max ${late_max} us at a ${period_us} us period): feedback missing $missing cycles, $overruns overruns in a row, gap $gap periods"
fi
rc=0
# ivpf-fw alone on the bus, stdin at end of file (as under systemd or a script): start-up is
# refused with exit 1, the cause and each drive's bring-up error printed (docs/firmware.md,
# "Start-up"); end of input is no operator command, and it must not stay waiting in a stop.
echo "e2e_vcan: ivpf-fw with no drives on the bus, stdin /dev/null"
log=/tmp/e2e_no_drives.log
"$bin/ivpf-fw" --can vcan0 --target 0.4,0,0.4 </dev/null >"$log" 2>&1 &
pid=$!
waited=0
while kill -0 "$pid" 2>/dev/null && [ "$waited" -lt 60 ]; do sleep 1; waited=$((waited + 1)); done
if kill -0 "$pid" 2>/dev/null; then
  kill "$pid"
  echo "e2e_vcan: FAIL: ivpf-fw still running after ${waited} s without drives"
  rc=1
fi
wait "$pid"
st=$?
cat "$log"
if [ "$st" -ne 1 ]; then echo "e2e_vcan: FAIL: exit status $st, want 1 (refused to start)"; rc=1; fi
grep -q "refusing to start: drive bring-up failed" "$log" || { echo "e2e_vcan: FAIL: no 'refusing to start' line"; rc=1; }
grep -q "bring-up failed: node " "$log" || { echo "e2e_vcan: FAIL: no drive bring-up error printed"; rc=1; }
if grep -q "operator stop" "$log"; then echo "e2e_vcan: FAIL: an operator stop nobody asked for"; rc=1; fi
echo "e2e_vcan: no drives: exit status $st after ${waited} s"

# Restarts (docs/firmware.md, "Start-up"): drives and sensor stay up while ivpf-fw is killed and
# started again. Killed (-9), the drives lose its heartbeat and go to Fault (EMCY 0x8130); the next
# ivpf-fw resets that fault and runs. A drive in Fault for another cause (over-temperature, injected
# on the drives' stdin) refuses the start by name under `startup_fault_reset: communication` and is
# reset under `all`. Times are scene time: wall time over the scale, from /proc/uptime.
now_cs() { awk '{printf "%d", $1 * 100}' /proc/uptime; }
restart_cfg() {  # $1 file, $2 policy
  cat > "$1" <<EOF2
can: vcan0
time_scale: $scale
target: {position: [0.45, 0.0, 0.4], tolerance: 0.01}
startup_fault_reset: $2
watchdog: {overrun_max_gap_periods: $gap, overrun_fault_cycles: $overruns, feedback_missing_cycles: $missing}
EOF2
}
# Starts ivpf-fw ($1 config, $2 log); waits until it runs or ends; sets fw_pid, fw_scene_s, fw_ran.
start_fw() {
  "$bin/ivpf-fw" --config "$1" </dev/null >"$2" 2>&1 &
  fw_pid=$!
  t0=$(now_cs)
  fw_ran=0
  # Bound: 5 s of scene time (the issue's target at time_scale 1) in wall time.
  limit=$((500 * scale))
  while [ $(($(now_cs) - t0)) -lt "$limit" ] && kill -0 "$fw_pid" 2>/dev/null; do
    if grep -q "ivpf-fw: running:" "$2"; then fw_ran=1; break; fi
    sleep 0.2
  done
  fw_scene_s=$(awk -v d=$(($(now_cs) - t0)) -v s="$scale" 'BEGIN{printf "%.2f", d / 100 / s}')
}
# Waits for the drives to notice the master's absence: 1 s of scene time (their consumer: 150 ms,
# then the fault reaction's ramp to rest).
drives_alone() { sleep "$scale"; }
echo "e2e_vcan: restarts: drives in Fault after a killed controller"
scen="$scenarios/paper_static_1.yaml"
rm -f /tmp/drives.in
mkfifo /tmp/drives.in
"$bin/ivpf-sim" e2e-drives "$scen" --can vcan0 --time-scale "$scale" --commands </tmp/drives.in >/tmp/restart_drives.log 2>&1 &
drives_pid=$!
exec 3>/tmp/drives.in
"$bin/ivpf-sim" e2e-sensor "$scen" --can vcan0 --time-scale "$scale" >/tmp/restart_sensor.log 2>&1 &
sensor_pid=$!
sleep 1
restart_cfg /tmp/restart_comm.yaml communication
restart_cfg /tmp/restart_all.yaml all
start_fw /tmp/restart_comm.yaml /tmp/restart_1.log
if [ "$fw_ran" != 1 ]; then echo "e2e_vcan: FAIL: first start: not running after ${fw_scene_s} s"; cat /tmp/restart_1.log; rc=1; fi
# Killed while running (the drives in Operation enabled): a stop before would leave them switched
# off, and their heartbeat consumer would then find nothing to fault.
# A drive's heartbeat consumer watches the master from the first heartbeat it receives after its
# configuration (CiA 301), and the master sends one every 50 ms: killed sooner after "running", the
# drives would not be watching yet and nothing would fault. So 0.3 s of scene time first.
sleep "$(awk -v s="$scale" 'BEGIN{print 0.3 * s}')"
if grep "STOP: " /tmp/restart_1.log; then echo "e2e_vcan: FAIL: the first controller stopped before it was killed"; rc=1; fi
kill -9 "$fw_pid"; wait "$fw_pid" 2>/dev/null
drives_alone
start_fw /tmp/restart_comm.yaml /tmp/restart_2.log
cat /tmp/restart_2.log
if [ "$fw_ran" = 1 ]; then
  echo "e2e_vcan: restart after kill -9: running again after ${fw_scene_s} s of scene time"
else
  echo "e2e_vcan: FAIL: restart after kill -9: not running after ${fw_scene_s} s"; rc=1
fi
resets=$(grep -c 'in Fault at start-up: 0x8130 (heartbeat or life guard error): reset (startup_fault_reset: communication)' /tmp/restart_2.log)
echo "e2e_vcan: restart after kill -9: $resets of 6 drives found in Fault (0x8130) and reset"
[ "$resets" = 6 ] || { echo "e2e_vcan: FAIL: the restart did not reset all six drives' 0x8130"; rc=1; }
echo "fault 3 fault" >&3  # drive 3 to Fault, EMCY 0x4210: the running controller stops (latched)
# Waits up to 2 s of scene time for the stop line. The drive sends its EMCY and then reports Fault
# in its statusword; which of the two the cycle sees first depends on how the guest schedules the
# frames' arrival (beside stress-ng the EMCY came first in one run of three), and either is the
# drive's fault: the stop must name joint 3 and one of them.
stop_re="STOP: (drive in Fault|EMCY received), joint 3"
waited=0
while ! grep -qE "$stop_re" /tmp/restart_2.log && [ "$waited" -lt $((10 * scale)) ]; do
  sleep 0.2; waited=$((waited + 1))
done
grep "STOP: " /tmp/restart_2.log
grep -qE "$stop_re" /tmp/restart_2.log ||
  { echo "e2e_vcan: FAIL: no stop on drive 3's injected fault"; tail -5 /tmp/restart_2.log; tail -5 /tmp/restart_drives.log; rc=1; }
kill -9 "$fw_pid"; wait "$fw_pid" 2>/dev/null
drives_alone
start_fw /tmp/restart_comm.yaml /tmp/restart_3.log
wait "$fw_pid"
st=$?
cat /tmp/restart_3.log
[ "$st" -eq 1 ] || { echo "e2e_vcan: FAIL: drive 3 over-temperature: exit status $st, want 1 (refused)"; rc=1; }
grep -q "drive 3: bring-up failed: node 3: in Fault at start-up, not reset: 0x4210 (excess temperature device), startup_fault_reset: communication" /tmp/restart_3.log ||
  { echo "e2e_vcan: FAIL: the refusal does not name drive 3's fault"; rc=1; }
drives_alone
start_fw /tmp/restart_all.yaml /tmp/restart_4.log
cat /tmp/restart_4.log
if [ "$fw_ran" = 1 ]; then
  echo "e2e_vcan: startup_fault_reset all: running after ${fw_scene_s} s of scene time"
else
  echo "e2e_vcan: FAIL: startup_fault_reset all: not running after ${fw_scene_s} s"; rc=1
fi
grep -q "drive 3: in Fault at start-up: 0x4210 (excess temperature device): reset (startup_fault_reset: all)" /tmp/restart_4.log ||
  { echo "e2e_vcan: FAIL: no reset of drive 3 under startup_fault_reset: all"; rc=1; }
kill -TERM "$fw_pid"; wait "$fw_pid"
st=$?
[ "$st" -eq 0 ] || { echo "e2e_vcan: FAIL: SIGTERM of a running controller: exit status $st, want 0"; rc=1; }
echo quit >&3
exec 3>&-
kill "$sensor_pid" 2>/dev/null
wait "$drives_pid" "$sensor_pid" 2>/dev/null
rm -f /tmp/drives.in
echo "e2e_vcan: restarts: done (exit status so far $rc)"

# The real drives' files (../shared/eds: natively from IVPF_E2E_EDS, in the VM the copies beside
# this script), each as separate processes: `ivpf-sim drives --eds FILE` (six drives of that file,
# the fixed units of the factor-group objects it lacks declared with --units) and ivpf-fw with a
# bus file naming it (mode auto, the standard feedback 0x606C, units configure, the same declared
# factor group). `ivpf-fw --check-bus` first prints the plan and the mode; ivpf-fw then runs 2 s of
# scene time towards the target from Operation enabled, without a sensor (require_sensor: false),
# its telemetry in a CSV; the drives report what their plants did. The feedback is right in SI
# when (per joint) the first feedback position is the plant's start (the position unit, absolute),
# the feedback velocity integrates to the feedback positions' change (velocity against position
# unit) and follows the command (the target's unit): sum(v qd) / sum(qd^2) within 0.8..1.2 for
# every joint commanded faster than 0.05 rad/s (a unit error is a factor 1.6, 3.2 or 57). The
# EPOS4 runs a second time with `mode: pv` in the bus file: profile velocity. These runs check the
# plan, the mode and the units, not the watchdogs (the restarts above and the paper runs below
# do, with the tolerances from the guest's lateness): their overrun and feedback watchdogs are at
# their largest settings (100 cycles), since a loaded host stalled the guest for 1.5 s of wall time
# (37 periods, twice the probe's worst) in one of them and stopped it with "cycle overrun". The bus
# file declares the drives' acceleration (`acceleration: 2`, the emulated plant's 2 rad/s^2) and the
# firmware's safety layer assumes the same (safety.joint_accel): in CSP and IP the master ramps the
# set-point within it, so the master's following-error supervision keeps its default 0.05 rad.
# Integrated at once, the IVPF's first command (joint 5 to 0.575 rad/s) had left both position-mode
# drives 0.08 rad behind (v^2 / 2a) and stopped them at 0.57 s (docs/can.md, "Interoperability").
eds_dir=${IVPF_E2E_EDS:-$here}
declared=131072,1,160,1,0xFC410300  # 2^17 increments per turn, 160:1, 10^-4 degree/s
real_drive() {  # $1 file, $2 mode (auto | pv), $3 label
  name=$(basename "$1"); dir=$(cd "$(dirname "$1")" && pwd)
  bus=/tmp/bus_$3.yml; cfg=/tmp/fw_$3.yaml; csv=/tmp/fw_$3.csv
  {
    echo "options: {dcf_path: $dir}"
    echo "master: {node_id: 127, bitrate: 1000000, sensor_rate: 0, sync_period: 4000, heartbeat_producer: 50}"
    echo "defaults:"
    echo "  dcf: $name"
    echo "  mode: $2"
    echo "  units: configure"
    echo "  encoder_increments: 131072"
    echo "  encoder_motor_revolutions: 1"
    echo "  gear_motor_revolutions: 160"
    echo "  gear_shaft_revolutions: 1"
    echo "  si_unit_velocity: 0xFC410300"
    echo "  acceleration: 2"
    echo "nodes:"
    for j in 1 2 3 4 5 6; do echo "  joint_$j: {node_id: $j}"; done
  } > "$bus"
  cat > "$cfg" <<EOF2
can: vcan0
time_scale: $scale
duration_s: 2
target: {position: [0.45, 0.0, 0.4], tolerance: 0.01}
watchdog: {require_sensor: false, overrun_max_gap_periods: 100, overrun_fault_cycles: 100, feedback_missing_cycles: 100}
safety: {joint_accel: 2}
telemetry: {csv: $csv, every: 1}
EOF2
  "$bin/ivpf-fw" --check-bus --bus "$bus" > "/tmp/check_$3.log" 2>&1
  st=$?
  plan=$(sed -n 's/^joint_1: node 1, [^:]*: \(.*\)$/\1/p' "/tmp/check_$3.log")
  want=$(echo "$plan" | sed -n 's/.*(\([0-9]*\)),.*/\1/p')
  echo "e2e_vcan: $3: --check-bus exit $st: joint_1 $plan; $(tail -1 "/tmp/check_$3.log")"
  if [ "$st" -ne 0 ] || [ -z "$want" ]; then
    echo "e2e_vcan: FAIL: $3: the plan is refused"; cat "/tmp/check_$3.log"; rc=1; return
  fi
  rm -f "$csv"
  "$bin/ivpf-sim" drives --can vcan0 --eds "$1" --units "$declared" --time-scale "$scale" --no-stdin \
    > "/tmp/drives_$3.log" 2>&1 &
  dpid=$!
  sleep 1
  "$bin/ivpf-fw" --config "$cfg" --bus "$bus" </dev/null > "/tmp/fw_$3.log" 2>&1
  st=$?
  kill -TERM "$dpid"; wait "$dpid"
  grep -q "ivpf-fw: running:" "/tmp/fw_$3.log" && [ "$st" -eq 0 ] ||
    { echo "e2e_vcan: FAIL: $3: ivpf-fw exit $st, not running for 2 s"; tail -20 "/tmp/fw_$3.log"; tail -8 "/tmp/drives_$3.log"; rc=1; return; }
  bad=0
  for j in 1 2 3 4 5 6; do
    line=$(grep "ivpf-sim drives: node $j: mode" "/tmp/drives_$3.log")
    m=$(echo "$line" | sed -n 's/.* mode \([0-9]*\),.*/\1/p')
    q0=$(echo "$line" | sed -n 's/.* plant start \([-0-9.]*\) rad.*/\1/p')
    [ "$m" = "$want" ] || { echo "e2e_vcan: FAIL: $3: drive $j runs mode '$m', the plan says $want"; bad=1; }
    r=$(awk -F, -v j="$j" -v q0="$q0" '
      NR == 1 || $4 != 1 { next }  # the header; rows not in state running (1)
      { t = $3 + 0; q = $(5 + j) + 0; v = $(11 + j) + 0; qd = $(23 + j) + 0 }
      n == 0 { qf = q; tp = t; vp = v }
      n > 0 { iv += 0.5 * (v + vp) * (t - tp); tp = t; vp = v }
      { n++; ql = q; vq += v * qd; qq += qd * qd; a = qd < 0 ? -qd : qd; if (a > peak) { peak = a; vpk = v; qpk = qd } }
      END {
        d0 = qf - q0; dq = ql - qf; e = dq - iv
        g = qq > 0 ? vq / qq : 1
        ok = (d0 < 1e-3 && d0 > -1e-3) && (e < 0.01 + 0.05 * (dq < 0 ? -dq : dq) && e > -0.01 - 0.05 * (dq < 0 ? -dq : dq)) && (peak < 0.05 || (g > 0.8 && g < 1.2))
        printf "%d start %.6f (plant %.6f) moved %.4f rad, integral of v %.4f rad, gain %.3f, at the peak command %.4f rad/s reads %.4f rad/s, %d rows\n", ok, qf, q0, dq, iv, g, qpk, vpk, n
      }' "$csv")
    echo "e2e_vcan: $3: joint $j mode $m: ${r#* }"
    [ "${r%% *}" = 1 ] || { echo "e2e_vcan: FAIL: $3: joint $j: feedback not in the plant's units"; bad=1; }
  done
  moving=$(awk -F, 'NR > 1 && $4 == 1 { for (j = 1; j <= 6; j++) { a = $(23 + j) + 0; if (a > 0.05 || a < -0.05) m[j] = 1 } } END { n = 0; for (j in m) n++; print n }' "$csv")
  [ "$moving" -ge 1 ] || { echo "e2e_vcan: FAIL: $3: no joint commanded faster than 0.05 rad/s in 2 s"; bad=1; }
  [ "$bad" = 0 ] && echo "e2e_vcan: $3: six drives of $name in mode $want (separate processes), 2 s of motion, feedback in SI ($moving joints faster than 0.05 rad/s)" || rc=1
}
found=0
for f in "$eds_dir"/*.eds "$eds_dir"/*.dcf; do
  [ -f "$f" ] || continue
  case "$(basename "$f")" in ivpf_cia402_drive.eds) continue ;; esac
  found=$((found + 1))
  label=$(basename "$f" | sed 's/[^A-Za-z0-9]/_/g')
  real_drive "$f" auto "$label"
  case "$(basename "$f")" in maxon_epos4*) real_drive "$f" pv "${label}_pv" ;; esac
done
[ "$found" -gt 0 ] || echo "e2e_vcan: *** SKIPPED: the real drives' files (../shared/eds) are absent"

# The paper's runs, then a task (docs/operate.md): task_three_goals' three goals queued by
# ivpf-ctl over the firmware's command socket while the sensor publishes a sphere coming down
# through the second leg's way; each leg's arrival (yes/no, time) compared with the in-process run.
for s in ${IVPF_E2E_LIST:-paper_dynamic_1 paper_dynamic_2 task_three_goals}; do
  echo "e2e_vcan: $s"
  "$bin/ivpf-sim" e2e "$scenarios/$s.yaml" --can vcan0 --fw "$bin/ivpf-fw" --ctl "$bin/ivpf-ctl" --compare \
    --time-scale "$scale" --duration "$duration" \
    --overrun-gap-periods "$gap" --overrun-fault-cycles "$overruns" --feedback-missing-cycles "$missing" || rc=1
done

# A task with a goal the firmware refuses (1.1 m from the base, docs/operate.md's example): the
# queue is refused as a whole, e2e names the refusal and fails, and the firmware is ended at once
# (bounded: 60 s of wall time beyond the start-up's).
echo "e2e_vcan: a task with an unreachable goal"
cat > /tmp/task_unreachable.yaml <<EOF2
name: task_unreachable
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
  hand: fine
  fingers: closed
targets:
  - position: [0.40, -0.20, 0.35]
  - position: [1.1, 0.0, 0.3]
  - position: [0.35, 0.15, 0.40]
obstacles:
  - {name: B, type: sphere, position: [0.45, 0.12, 0.28], radius: 0.05}
simulation:
  duration: 5
EOF2
t0=$(now_cs)
"$bin/ivpf-sim" e2e /tmp/task_unreachable.yaml --can vcan0 --fw "$bin/ivpf-fw" --ctl "$bin/ivpf-ctl" --time-scale "$scale" \
  --overrun-gap-periods "$gap" --overrun-fault-cycles "$overruns" --feedback-missing-cycles "$missing" >/tmp/task_unreachable.log 2>&1
st=$?
waited=$(( ($(now_cs) - t0) / 100 ))
grep -E "rejected|ivpf-ctl|exit status" /tmp/task_unreachable.log
if [ "$st" -eq 0 ]; then echo "e2e_vcan: FAIL: a task with an unreachable goal: exit status 0"; rc=1; fi
grep -q "the firmware rejected the task: unreachable: goals\[1\]: goal \[1.1000,0.0000,0.3000\]: unreachable" /tmp/task_unreachable.log ||
  { echo "e2e_vcan: FAIL: the refusal is not named"; tail -20 /tmp/task_unreachable.log; rc=1; }
if [ "$waited" -gt $((10 * scale + 120)) ]; then echo "e2e_vcan: FAIL: the refused task took ${waited} s of wall time"; rc=1; fi
echo "e2e_vcan: a task with an unreachable goal: exit status $st after ${waited} s of wall time"

# An imperfect sensor on the bus (docs/scenarios.md, "The sensor"): paper_dynamic_2 with the sensor
# at 30 Hz, 60 ms latency, 2 mm noise (seed 1). e2e-sensor runs the same sensor model as the
# in-process run and puts each list's age in its list end (sensor protocol v2); the firmware is
# told the sensor (its `sensor:` section) and extrapolates from the capture. The two runs draw the
# same errors but not at the same scene times (the bus sensor captures from its own start), which
# moves a run as another seed does: in process, seeds 1-3 agree within 12 ms of arrival time, 1.2
# mm of clearance and 4.5 mm of path, inside the comparison's tolerances.
echo "e2e_vcan: paper_dynamic_2 with an imperfect sensor"
sed 's/^simulation:/simulation:\n  sensor_rate: 30\n  sensor_latency: 0.06\n  sensor_noise: 0.002\n  sensor_seed: 1/' \
  "$scenarios/paper_dynamic_2.yaml" > /tmp/paper_dynamic_2_sensor.yaml
grep -q "sensor_latency: 0.06" /tmp/paper_dynamic_2_sensor.yaml || { echo "e2e_vcan: FAIL: the sensor keys were not added"; rc=1; }
"$bin/ivpf-sim" e2e /tmp/paper_dynamic_2_sensor.yaml --can vcan0 --fw "$bin/ivpf-fw" --compare --time-scale "$scale" \
  --duration "$duration" --overrun-gap-periods "$gap" --overrun-fault-cycles "$overruns" --feedback-missing-cycles "$missing" || rc=1
echo "e2e_vcan: exit status $rc"
exit $rc
