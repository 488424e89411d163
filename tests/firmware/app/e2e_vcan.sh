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
# (0: the scenario's own duration): static I and dynamic II both arrive, so the compare checks
# arrival, time and clearances of the whole run against the in-process run of the same cycle.
if [ -n "${IVPF_E2E_BIN:-}" ]; then scale=${IVPF_E2E_TIME_SCALE:-1}; else scale=${IVPF_E2E_TIME_SCALE:-10}; fi
duration=${IVPF_E2E_DURATION:-0}
# The overrun watchdog in the VM: TCG on a shared host stalls the guest for up to ~300 ms (7
# periods) when the host is loaded, which is the emulation, not the program; the watchdog's own
# behaviour is tested in test_firmware_cycle. Natively the firmware's defaults (4 periods, 3 in a row).
if [ -n "${IVPF_E2E_BIN:-}" ]; then gap=${IVPF_E2E_GAP_PERIODS:-4}; overruns=3; else gap=${IVPF_E2E_GAP_PERIODS:-12}; overruns=6; fi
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
for s in ${IVPF_E2E_LIST:-paper_static_1 paper_dynamic_2}; do
  echo "e2e_vcan: $s"
  "$bin/ivpf-sim" e2e "$scenarios/$s.yaml" --can vcan0 --fw "$bin/ivpf-fw" --compare --time-scale "$scale" --duration "$duration" \
    --overrun-gap-periods "$gap" --overrun-fault-cycles "$overruns" || rc=1
done
echo "e2e_vcan: exit status $rc"
exit $rc
