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
for s in ${IVPF_E2E_LIST:-paper_static_1 paper_dynamic_2}; do
  echo "e2e_vcan: $s"
  "$bin/ivpf-sim" e2e "$scenarios/$s.yaml" --can vcan0 --fw "$bin/ivpf-fw" --compare --time-scale "$scale" --duration "$duration" \
    --overrun-gap-periods "$gap" --overrun-fault-cycles "$overruns" || rc=1
done
echo "e2e_vcan: exit status $rc"
exit $rc
