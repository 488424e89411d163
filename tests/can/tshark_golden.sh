#!/usr/bin/env bash
# Every golden candump trace, converted to a SocketCAN pcap, decoded by tshark's CANopen dissector
# (an independent decoder): every frame decodes as CANopen, none is malformed or carries an expert
# warning or error, and the SDO writes of the configuration appear where the trace has a bring-up.
# A deliberately broken trace must be caught, so the check itself can fail.
#   tshark_golden.sh CANDUMP_TO_PCAP GOLDEN_DIR WORK_DIR
set -euo pipefail
conv=$1 golden=$2 work=$3
mkdir -p "$work"
if ! command -v tshark >/dev/null; then
  echo "tshark_golden: tshark not installed (scripts/install-deps installs it)" >&2
  exit 1
fi
ts() { tshark -r "$1" -d "can.subdissector=canopen" "${@:2}" 2>/dev/null; }
fail=0
check() {  # name pcap: prints "frames canopen bad"
  local frames canopen bad
  frames=$(ts "$2" | wc -l)
  canopen=$(ts "$2" -Y canopen | wc -l)
  bad=$(ts "$2" -Y "_ws.malformed || _ws.expert.severity >= 0x00600000" | wc -l)
  echo "$frames $canopen $bad"
}
total=0
for log in "$golden"/*.log; do
  name=$(basename "$log" .log)
  pcap="$work/$name.pcap"
  lines=$(grep -c . "$log")
  n=$("$conv" "$log" "$pcap")
  read -r frames canopen bad < <(check "$name" "$pcap")
  sdo_cfg=$(ts "$pcap" -Y "canopen.sdo.ccs == 1 && (canopen.sdo.main_idx == 0x1600 || canopen.sdo.main_idx == 0x1a00 || canopen.sdo.main_idx == 0x1400 || canopen.sdo.main_idx == 0x1800)" | wc -l)
  status=ok
  if [ "$n" != "$lines" ] || [ "$frames" != "$lines" ] || [ "$canopen" != "$lines" ] || [ "$bad" != 0 ]; then
    status=FAIL
    fail=1
  fi
  if grep -q "000#82" "$log" && [ "$sdo_cfg" -lt 6 ]; then
    status="FAIL (no PDO configuration writes)"
    fail=1
  fi
  total=$((total + frames))
  printf 'tshark_golden: %-20s %4d frames, %4d CANopen, %d malformed/expert, %3d PDO-configuration SDO writes: %s\n' \
    "$name" "$frames" "$canopen" "$bad" "$sdo_cfg" "$status"
done
# The control: an SDO with 3 data bytes and an EMCY with 2 must be flagged.
printf '(0000000000.000000) vcan0 601#2F6060\n(0000000000.000000) vcan0 081#1000\n(0000000000.000000) vcan0 181#2700\n' \
  > "$work/broken.log"
"$conv" "$work/broken.log" "$work/broken.pcap" >/dev/null
read -r _ _ bad < <(check broken "$work/broken.pcap")
if [ "$bad" != 2 ]; then
  echo "tshark_golden: the broken control trace gave $bad flagged frames, want 2: the check sees nothing" >&2
  fail=1
else
  echo "tshark_golden: control trace: 2 of 3 frames flagged malformed, as they should"
fi
echo "tshark_golden: $total golden frames decoded"
exit $fail
