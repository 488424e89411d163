#!/usr/bin/env bash
# ctest package_can_script: firmware/app/deploy/ivpf-can, what ivpf-can@IFACE.service runs, against
# a stand-in `ip` first in PATH that answers `ip -details link show` as iproute2 does for a CAN
# controller, a vcan and a missing interface, records every other call, and fails the steps it is
# told to fail. (The real interfaces: the booted-system test, tests/systemd/.)
#   can_script.sh SOURCE_DIR
set -euo pipefail
script=$1/firmware/app/deploy/ivpf-can
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/bin"
cat > "$tmp/bin/ip" <<'IP'
#!/bin/sh
# State: $IP_STATE/KIND (can | vcan | eth | missing), $IP_STATE/up (exists: up), $IP_FAIL (a word
# of the call that makes it fail, e.g. bitrate).
echo "ip $*" >> "$IP_STATE/calls"
if [ "$1" = -details ]; then
  kind=$(cat "$IP_STATE/KIND")
  [ "$kind" = missing ] && { echo "Device \"$5\" does not exist." >&2; exit 1; }
  flags="<NOARP,ECHO>"; [ -e "$IP_STATE/up" ] && flags="<NOARP,UP,LOWER_UP,ECHO>"
  case $kind in
    can)  printf '5: %s: %s mtu 16 qdisc pfifo_fast state DOWN mode DEFAULT group default qlen 10\n    link/can  promiscuity 0 minmtu 0 maxmtu 0 \n    can state STOPPED restart-ms 0 \n\t  bitrate 500000 sample-point 0.875 \n' "$5" "$flags" ;;
    vcan) printf '3: %s: %s mtu 72 qdisc noqueue state UNKNOWN mode DEFAULT group default qlen 1000\n    link/can  promiscuity 0 minmtu 0 maxmtu 0 \n    vcan addrgenmode none numtxqueues 1 numrxqueues 1 \n' "$5" "$flags" ;;
    eth)  printf '2: %s: %s mtu 1500 qdisc fq_codel state UP mode DEFAULT group default qlen 1000\n    link/ether 52:54:00:12:34:56 brd ff:ff:ff:ff:ff:ff promiscuity 0 \n    veth addrgenmode eui64 \n' "$5" "$flags" ;;
  esac
  exit 0
fi
if [ -n "${IP_FAIL:-}" ]; then
  case " $* " in *" $IP_FAIL "*) echo "RTNETLINK answers: Operation not supported" >&2; exit 2 ;; esac
fi
case " $* " in *" down "*) rm -f "$IP_STATE/up" ;; *" up "*) : > "$IP_STATE/up" ;; esac
exit 0
IP
chmod +x "$tmp/bin/ip"
export IP_STATE=$tmp/state
n=0
fail() { echo "FAIL: $*"; exit 1; }
# run NAME KIND UP(0|1) ACTION [IP_FAIL]: runs the script; sets rc, out, calls, up
run() {
  n=$((n + 1))
  rm -rf "$IP_STATE"
  mkdir "$IP_STATE"
  echo "$2" > "$IP_STATE/KIND"
  [ "$3" = 1 ] && : > "$IP_STATE/up"
  : > "$IP_STATE/calls"
  set +e
  out=$(PATH="$tmp/bin:$PATH" IP_FAIL=${5:-} IVPF_CAN_BITRATE=1000000 IVPF_CAN_RESTART_MS=100 IVPF_CAN_TXQUEUELEN=16 \
        IVPF_CAN_OPTIONS="sample-point 0.875" sh "$script" "$4" can0 2>&1)
  rc=$?
  set -e
  calls=$(grep -v -- -details "$IP_STATE/calls" || true)
  up=0
  [ -e "$IP_STATE/up" ] && up=1
  echo "--- $1: exit $rc, up $up"
  printf '%s\n' "$out" | sed 's/^/    /'
}

run "CAN controller, up" can 1 up
[ "$rc" = 0 ] && [ "$up" = 1 ] || fail "a CAN controller was not brought up"
[ "$calls" = "ip link set dev can0 down
ip link set dev can0 type can bitrate 1000000 restart-ms 100 sample-point 0.875
ip link set dev can0 txqueuelen 16
ip link set dev can0 up" ] || fail "calls for a CAN controller: $calls"

run "vcan: no bit timing" vcan 0 up
[ "$rc" = 0 ] && [ "$up" = 1 ] || fail "a vcan was not brought up"
grep -q "vcan interface without bit timing: bitrate and restart-ms not set" <<<"$out" || fail "no line for the skipped bit rate"
grep -q "type can" <<<"$calls" && fail "bit timing set on a vcan: $calls"

run "bit rate refused by the driver, was up" can 1 up bitrate
[ "$rc" = 1 ] || fail "a failed bit rate did not fail the unit"
[ "$up" = 1 ] || fail "the interface was left down after a failed step"
grep -q "setting bitrate 1000000 restart-ms 100 failed: RTNETLINK answers: Operation not supported" <<<"$out" || fail "the failed step is not named"

run "bit rate refused, was down" can 0 up bitrate
[ "$rc" = 1 ] && [ "$up" = 0 ] || fail "an interface that was down was brought up after a failure"

run "missing interface" missing 0 up
[ "$rc" = 1 ] || fail "a missing interface did not fail the start"
grep -q "can0 does not exist" <<<"$out" || fail "no line naming the missing interface"

run "not CAN" eth 1 up
[ "$rc" = 1 ] && grep -q "not a CAN interface" <<<"$out" || fail "another kind of interface was accepted"
[ -z "$calls" ] || fail "an interface that is not CAN was changed: $calls"

run "stop" can 1 down
[ "$rc" = 0 ] && [ "$up" = 0 ] || fail "stop did not bring it down"

run "stop, adapter gone" missing 0 down
[ "$rc" = 0 ] || fail "stop failed on a missing interface"
grep -q "does not exist (any more): nothing to bring down" <<<"$out" || fail "no line for the missing interface on stop"

echo "ok: ivpf-can: $n cases"
