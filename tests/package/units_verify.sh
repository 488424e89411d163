#!/usr/bin/env bash
# ctest package_units_verify: systemd-analyze verify accepts ivpf-fw.service and
# ivpf-can@can0.service exactly as packaged (firmware/app/deploy/), with no warning at all, and rejects
# a broken copy (so the check can fail). Needs no running systemd: verify loads the units offline.
# The only change to the files: ExecStart's /usr/bin/ivpf-fw is the build's binary (verify checks
# that every command exists and is executable).
#   units_verify.sh SOURCE_DIR IVPF_FW_BINARY
set -euo pipefail
src=$1
fw=$2
command -v systemd-analyze >/dev/null || { echo "FAIL: systemd-analyze missing (scripts/install-deps --package)"; exit 1; }
[ -x "$fw" ] || { echo "FAIL: $fw is not built"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

verify() {  # verify DIR UNIT...: 0 only when systemd-analyze exits 0 and prints nothing
  local dir=$1
  shift
  local out
  set +e
  out=$(SYSTEMD_UNIT_PATH="$dir:" systemd-analyze verify --man=no "$@" 2>&1)
  local rc=$?
  set -e
  printf '%s' "$out" > "$dir/verify.log"
  [ $rc -eq 0 ] && [ -z "$out" ]
}

mkdir "$tmp/units"
cp "$src/firmware/app/deploy/ivpf-fw.service" "$src/firmware/app/deploy/ivpf-can@.service" "$tmp/units/"
grep -q '^ExecStart=/usr/bin/ivpf-fw ' "$tmp/units/ivpf-fw.service" || { echo "FAIL: ExecStart is not /usr/bin/ivpf-fw"; exit 1; }
sed -i "s|^ExecStart=/usr/bin/ivpf-fw |ExecStart=$fw |" "$tmp/units/ivpf-fw.service"
# ... and the interface unit's /usr/libexec/ivpf-fw/ivpf-can the source tree's script.
grep -q '^ExecStart=/usr/libexec/ivpf-fw/ivpf-can up %i$' "$tmp/units/ivpf-can@.service" || { echo "FAIL: ivpf-can@ does not run ivpf-can up"; exit 1; }
sed -i "s|=/usr/libexec/ivpf-fw/ivpf-can |=$src/firmware/app/deploy/ivpf-can |" "$tmp/units/ivpf-can@.service"
if ! verify "$tmp/units" ivpf-fw.service ivpf-can@can0.service; then
  echo "FAIL: systemd-analyze verify:"
  cat "$tmp/units/verify.log"
  exit 1
fi
echo "ok: systemd-analyze verify ivpf-fw.service ivpf-can@can0.service: no findings ($(systemd-analyze --version | head -1))"

# The unit's settings that the deployment relies on (docs/deploy.md).
unit=$src/firmware/app/deploy/ivpf-fw.service
for want in '^Type=notify$' '^WatchdogSec=' '^Restart=on-failure$' '^RestartPreventExitStatus=2 3$' '^StartLimitBurst=' \
            '^User=ivpf$' '^AmbientCapabilities=CAP_SYS_NICE CAP_IPC_LOCK$' '^CapabilityBoundingSet=CAP_SYS_NICE CAP_IPC_LOCK$' \
            '^Requires=ivpf-can@can0.service$' '^After=ivpf-can@can0.service$' '^StandardError=journal$' \
            '^StandardInput=null$' '^SuccessExitStatus=3$' '^RestrictAddressFamilies=AF_CAN AF_UNIX AF_NETLINK$'; do
  grep -qE "$want" "$unit" || { echo "FAIL: ivpf-fw.service has no line matching $want"; exit 1; }
done
# The service's interface and the configuration's must be the same one.
cfg_can=$(sed -n 's/^can: *\([a-z0-9]*\).*/\1/p' "$src/firmware/app/deploy/ivpf-fw.yaml")
[ "$cfg_can" = can0 ] || { echo "FAIL: /etc/ivpf/ivpf-fw.yaml names '$cfg_can', the unit requires ivpf-can@can0"; exit 1; }
can_unit=$src/firmware/app/deploy/ivpf-can@.service
for want in '^EnvironmentFile=-/etc/ivpf/can.conf$' '^EnvironmentFile=-/etc/ivpf/can-%i.conf$' \
            '^BindsTo=sys-subsystem-net-devices-%i.device$' '^ExecStop=/usr/libexec/ivpf-fw/ivpf-can down %i$'; do
  grep -qE "$want" "$can_unit" || { echo "FAIL: ivpf-can@.service has no line matching $want"; exit 1; }
done
for want in 'bitrate "\$bitrate" restart-ms "\$restart_ms"' 'txqueuelen "\$txqueuelen"' 'IVPF_CAN_BITRATE' 'IVPF_CAN_RESTART_MS' \
            'IVPF_CAN_TXQUEUELEN' 'IVPF_CAN_OPTIONS'; do
  grep -qE "$want" "$src/firmware/app/deploy/ivpf-can" || { echo "FAIL: ivpf-can has no line matching $want"; exit 1; }
done
echo "ok: watchdog, restart limit, user and capabilities, CAN ordering, journal, interface settings present"

# The check can fail: an unknown key, a command that does not exist, a missing dependency.
mkdir "$tmp/bad"
for breakage in 's/^WatchdogSec=2s$/WatchdogSecs=2s/' 's|^ExecStop=[^ ]*ivpf-can |ExecStop=/usr/libexec/ivpf-fw/no-such-script |' \
                's/^Requires=ivpf-can@can0.service$/Requires=ivpf-cam@can0.service/'; do
  cp "$tmp/units/"*.service "$tmp/bad/"
  sed -i "$breakage" "$tmp/bad/ivpf-fw.service" "$tmp/bad/ivpf-can@.service"
  if cmp -s "$tmp/bad/ivpf-fw.service" "$tmp/units/ivpf-fw.service" && cmp -s "$tmp/bad/ivpf-can@.service" "$tmp/units/ivpf-can@.service"; then
    echo "FAIL: breakage '$breakage' changed nothing"
    exit 1
  fi
  if verify "$tmp/bad" ivpf-fw.service ivpf-can@can0.service; then
    echo "FAIL: verify accepted a broken unit ($breakage)"
    exit 1
  fi
  echo "ok: a broken copy is rejected ($breakage): $(head -1 "$tmp/bad/verify.log")"
done
